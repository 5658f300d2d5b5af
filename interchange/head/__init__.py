"""Clubhead mass properties: mesh reading and checks, exact mesh integration, materials, the
head manifest and assembly, the head document writer and the parametric driver head
(docs/mesh-inertia.md)."""
