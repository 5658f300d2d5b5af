"""The article's three example documents, bundled exactly as printed (see docs/wire-formats.md)."""
