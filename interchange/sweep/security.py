"""Which Dask schedulers a sweep connects to, and how: the address policy and the TLS settings.

A Dask scheduler runs whatever functions its clients send (pickled), and
``Client.upload_file`` ships code the same way: anyone who can reach a scheduler's port runs
code as the user its workers run as. So :func:`scheduler_connection` accepts

* ``tls://host:port``, with certificates (Dask's :class:`distributed.security.Security`): from
  the files given (:class:`TlsFiles`, the CLI's ``--tls-ca-file``, ``--tls-cert`` and
  ``--tls-key``) or, when none are given, from the Dask configuration
  (``distributed.comm.tls.ca-file``, ``distributed.comm.tls.client.cert`` and ``.key``), the
  way ``Security()`` reads it. Every file is read and checked before anything connects, so a
  missing file, a certificate that is not one, a key that does not match or is encrypted is an
  error naming the file;
* ``tcp://host:port`` (or a bare ``host:port``, which Dask takes as tcp) to a loopback address
  only: 127.0.0.0/8, ::1, ``localhost`` (loopback by definition, RFC 6761), or a name that
  resolves to loopback addresses only. Any other host (a name that does not resolve included)
  is refused unless ``insecure`` is set, for a network the user trusts.

Other schemes (``inproc``, ``ucx``, ``ws``, ``wss``) are refused. A refusal is a
:class:`~interchange.errors.UsageError` (exit 2); a certificate that cannot be used is an
:class:`~interchange.errors.InterchangeError` (exit 1), as is a failed connection
(:func:`connection_error`). Only TLS needs Dask installed here: the address policy is plain
Python.
"""

from __future__ import annotations

import ipaddress
import socket
import ssl
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.errors import InterchangeError, UsageError

__all__ = ["TlsFiles", "SchedulerConnection", "split_scheduler_address", "is_loopback_host",
           "scheduler_connection", "client_security", "connection_error"]

#: The schemes a sweep connects over.
SCHEMES = ("tcp", "tls")

_DASK_MISSING = 'interchange sweep runs on Dask distributed: pip install "interchange-golf[scale]"'

#: Each TLS setting: the Security attribute, the CLI option, the Dask configuration key.
_SETTINGS = {
    "ca_file": ("tls_ca_file", "--tls-ca-file", "distributed.comm.tls.ca-file"),
    "cert": ("tls_client_cert", "--tls-cert", "distributed.comm.tls.client.cert"),
    "key": ("tls_client_key", "--tls-key", "distributed.comm.tls.client.key"),
}


@dataclass(frozen=True)
class TlsFiles:
    """The client's TLS files, as the CLI's options give them (None: not given). ``ca_file``
    holds the CA certificate(s) that signed the scheduler's certificate; ``cert`` this client's
    certificate, signed by a CA the scheduler trusts; ``key`` its unencrypted private key (None:
    the key is in ``cert``). All PEM."""

    ca_file: str | None = None
    cert: str | None = None
    key: str | None = None

    def given(self) -> bool:
        return any(v is not None for v in (self.ca_file, self.cert, self.key))


@dataclass(frozen=True)
class SchedulerConnection:
    """An external scheduler the policy accepts: its address with the scheme written out
    (``tcp://`` for a bare ``host:port``), the Dask ``Security`` to connect with (None for
    tcp), and a one-line ``warning`` when the connection is plain tcp to a host that is not
    loopback (allowed by ``insecure``). ``tls_sources`` describes where the CA and the client
    certificate came from, for error messages."""

    address: str
    scheme: str
    host: str
    security: Any = None
    warning: str | None = None
    tls_sources: dict[str, str] | None = None


def split_scheduler_address(address: str) -> tuple[str, str, int | None]:
    """``(scheme, host, port)`` of a scheduler address, as Dask reads it: ``tcp`` when there is
    no scheme, IPv6 in brackets (``tls://[::1]:8786``), the port None when absent. Raises
    :class:`UsageError` for a scheme other than tcp or tls, or an address that is not one."""
    scheme, sep, location = address.strip().partition("://")
    if not sep:
        scheme, location = "tcp", scheme
    scheme = scheme.lower()
    if scheme not in SCHEMES:
        raise UsageError(f"--scheduler {address}: a sweep connects over tls:// (or tcp:// on "
                         f"this machine), not {scheme}://")
    if location.startswith("["):
        host, bracket, tail = location[1:].partition("]")
        port_text = tail[1:] if tail.startswith(":") else None
        if not bracket or (tail and port_text is None):
            raise UsageError(f"--scheduler {address}: not host:port")
    else:
        host, colon, port_text = location.rpartition(":")
        if not colon:
            host, port_text = port_text, None
        elif ":" in host:
            raise UsageError(f"--scheduler {address}: an IPv6 address needs brackets, as in "
                             f"{scheme}://[::1]:8786")
    if not host or "/" in host or "/" in (port_text or ""):
        raise UsageError(f"--scheduler {address}: not host:port")
    port = None
    if port_text is not None:
        if not (port_text.isascii() and port_text.isdigit()) or not 0 < int(port_text) < 65536:
            raise UsageError(f"--scheduler {address}: the port must be a number from 1 to "
                             f"65535")
        port = int(port_text)
    return scheme, host, port


def _ip(text: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        ip = ipaddress.ip_address(text)
    except ValueError:
        return None
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        return ip.ipv4_mapped  # ::ffff:127.0.0.1 is 127.0.0.1
    return ip


def _resolve(host: str) -> list[str]:
    """The addresses ``host`` resolves to (none when it does not)."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError):  # socket.gaierror is an OSError
        return []
    return sorted({str(info[4][0]) for info in infos})


def _loopback(host: str) -> tuple[bool, str]:
    """Whether ``host`` is loopback, and if not, why (the name is resolved once)."""
    ip = _ip(host)
    if ip is not None:
        return ip.is_loopback, "is not a loopback address"
    if host.rstrip(".").lower() == "localhost":
        return True, ""
    addresses = _resolve(host)
    if not addresses:
        return False, "does not resolve, so it may be any machine"
    if all((found := _ip(a)) is not None and found.is_loopback for a in addresses):
        return True, ""
    return False, f"resolves to {', '.join(addresses)}, not only to loopback addresses"


def is_loopback_host(host: str) -> bool:
    """Whether ``host`` (an IP address or a name, without brackets) is this machine's loopback:
    an address in 127.0.0.0/8 or ::1, ``localhost``, or a name that resolves to loopback
    addresses only. A name that does not resolve is not loopback."""
    return _loopback(host)[0]


def scheduler_connection(address: str | None, *, insecure: bool = False,
                         tls: TlsFiles | None = None) -> SchedulerConnection | None:
    """The connection to the scheduler at ``address`` (None: a LocalCluster, returns None),
    checked against the policy of the module docstring. ``insecure`` allows plain tcp to a
    host that is not loopback; ``tls`` gives the certificates for a tls:// address. Raises
    :class:`UsageError` for a refused address or options that do not apply to it, and
    :class:`InterchangeError` for a certificate file that cannot be used."""
    tls = tls or TlsFiles()
    if address is None:
        if insecure:
            raise UsageError("--insecure applies to a --scheduler tcp:// address (the local "
                             "cluster listens on 127.0.0.1 only)")
        if tls.given():
            raise UsageError("--tls-ca-file, --tls-cert and --tls-key apply to a --scheduler "
                             "tls:// address")
        return None
    scheme, host, port = split_scheduler_address(address)
    location = f"[{host}]" if ":" in host else host
    normalized = f"{scheme}://{location}" + (f":{port}" if port is not None else "")
    if scheme == "tls":
        if insecure:
            raise UsageError(f"--insecure is for plain tcp://; {normalized} is encrypted and "
                             f"authenticated with TLS")
        security, sources = client_security(tls)
        return SchedulerConnection(normalized, scheme, host, security, None, sources)
    if tls.given():
        raise UsageError(f"--tls-ca-file, --tls-cert and --tls-key are for a tls:// scheduler; "
                         f"{normalized} is plain tcp")
    loopback, why_not = _loopback(host)
    if loopback:
        return SchedulerConnection(normalized, scheme, host)
    if not insecure:
        raise UsageError(
            f"refusing {normalized}: {host} {why_not}, and plain tcp is neither "
            f"authenticated nor encrypted. A Dask scheduler runs any function it is sent, so "
            f"anyone who can reach that port can run code as its workers' user. Use a tls:// "
            f"scheduler (--tls-ca-file, --tls-cert, --tls-key; docs/sweep.md), or --insecure "
            f"on a network you trust")
    return SchedulerConnection(
        normalized, scheme, host,
        warning=f"--insecure: plain tcp to {normalized[len('tcp://'):]}, which is not this "
                f"machine: anyone who can reach that port can run code on the workers and read "
                f"or change the rows")


def _describe(value: str, source: str) -> str:
    return (f"{value} ({source})" if "\n" not in value
            else f"the PEM text in {source}")


def client_security(tls: TlsFiles | None = None) -> tuple[Any, dict[str, str]]:
    """The Dask ``Security`` of a TLS client, and where its CA and certificate came from.

    The CA and the client's certificate are ``tls``'s files when given, else the Dask
    configuration's (as ``Security()`` reads it). The key comes with its certificate: a
    certificate given without a key is taken to hold its key. Encryption is required. Raises
    :class:`UsageError` when the CA or the client's certificate is given nowhere (or a key
    without its certificate), and :class:`InterchangeError`, naming the file, when a file
    cannot be read, holds no certificate or key, or its key does not match or is encrypted."""
    tls = tls or TlsFiles()
    try:
        import dask
        from distributed.security import Security
    except ImportError:
        raise UsageError(_DASK_MISSING) from None
    if tls.key is not None and tls.cert is None:
        raise UsageError("--tls-key is the key of --tls-cert: give --tls-cert too")
    values: dict[str, str | None] = {}
    sources: dict[str, str] = {}
    for name, (_, option, config_key) in _SETTINGS.items():
        given = getattr(tls, name)
        if given is not None or (name == "key" and tls.cert is not None):
            values[name], sources[name] = given, option  # a certificate and its key pair up
        else:
            values[name] = dask.config.get(config_key, None)
            sources[name] = f"{config_key} in the Dask configuration"
    missing = [f"{what} ({_SETTINGS[name][1]}, or {_SETTINGS[name][2]} in the Dask "
               f"configuration)"
               for name, what in (("ca_file", "the CA certificate"),
                                  ("cert", "this client's certificate"))
               if not values[name]]
    if missing:
        raise UsageError(f"a tls:// scheduler needs {' and '.join(missing)}: for example "
                         f"--tls-ca-file ca.pem --tls-cert client.pem --tls-key client-key.pem")
    _check_files(values, sources)
    try:
        security = Security(require_encryption=True,
                            **{_SETTINGS[n][0]: v for n, v in values.items()})
        security.get_connection_args("client")  # builds the SSL context, as connecting does
    except (ssl.SSLError, OSError, ValueError) as exc:
        raise InterchangeError(f"the TLS settings cannot be used: {exc}") from None
    return security, {n: _describe(v, sources[n]) for n, v in values.items() if v}


def _check_files(values: dict[str, str | None], sources: dict[str, str]) -> None:
    """Read each file given and try it as Dask will (PEM text given in the configuration is
    left to Dask's own checks)."""
    data: dict[str, bytes] = {}
    for name, value in values.items():
        if value and "\n" not in value:
            try:
                data[name] = Path(value).read_bytes()
            except OSError as exc:
                raise InterchangeError(f"{_describe(value, sources[name])}: cannot read it: "
                                       f"{exc.strerror or exc}") from None
    ca, cert, key = values["ca_file"], values["cert"], values["key"]
    if "ca_file" in data:
        try:
            context = ssl.create_default_context(ssl.Purpose.SERVER_AUTH, cafile=ca)
        except ssl.SSLError as exc:
            raise InterchangeError(f"{_describe(ca, sources['ca_file'])}: holds no CA "
                                   f"certificate in PEM format ({exc.reason or exc})") from None
    else:
        context = ssl.create_default_context(ssl.Purpose.SERVER_AUTH)
    if "cert" not in data or (key and "key" not in data):
        return
    if b"-----BEGIN CERTIFICATE-----" not in data["cert"]:
        raise InterchangeError(f"{_describe(cert, sources['cert'])}: holds no certificate in "
                               f"PEM format")
    key_name = "key" if key else "cert"
    if b"PRIVATE KEY-----" not in data[key_name]:
        raise InterchangeError(
            f"{_describe(cert, sources['cert'])}: holds no private key: give it with --tls-key"
            if key_name == "cert" else
            f"{_describe(key, sources['key'])}: holds no private key in PEM format")
    asked: list[bool] = []

    def passphrase() -> bytes:
        asked.append(True)
        return b""

    try:
        context.load_cert_chain(cert, key or None, password=passphrase)
    except ssl.SSLError as exc:
        holder = _describe(values[key_name], sources[key_name])
        if asked:
            raise InterchangeError(f"{holder}: the private key is encrypted; Dask reads keys "
                                   f"without a passphrase") from None
        if exc.reason == "KEY_VALUES_MISMATCH":
            raise InterchangeError(f"{holder}: not the private key of "
                                   f"{_describe(cert, sources['cert'])}") from None
        raise InterchangeError(f"{_describe(cert, sources['cert'])} with {holder}: not a "
                               f"certificate and its private key ({exc})") from None


def _ssl_error(exc: BaseException) -> ssl.SSLError | None:
    """The TLS failure behind ``exc``: an ``ssl.SSLError`` in its chain, or one that Dask has
    turned into the text of its own error (a refused client certificate arrives either way,
    depending on which side of the handshake notices first)."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, ssl.SSLError):
            return current
        text = str(current)
        if "[SSL:" in text or "SSLError" in text:
            return ssl.SSLError(text)
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None


def connection_error(connection: SchedulerConnection, exc: BaseException) -> InterchangeError:
    """The error to report when connecting to ``connection`` raised ``exc``: a failed TLS
    handshake says which side refused and which files to check; anything else says the
    scheduler cannot be reached."""
    address = connection.address
    failure = _ssl_error(exc) if connection.scheme == "tls" else None
    sources = connection.tls_sources or {}
    if isinstance(failure, ssl.SSLCertVerificationError):
        return InterchangeError(
            f"the TLS handshake with the Dask scheduler at {address} failed: its certificate "
            f"is not signed by the CA in {sources.get('ca_file', 'the CA file')} "
            f"({failure.verify_message or failure})")
    if failure is not None:
        return InterchangeError(
            f"the TLS handshake with the Dask scheduler at {address} failed "
            f"({type(failure).__name__}: {failure}): the scheduler closed the connection, most "
            f"likely because it does not accept this client's certificate "
            f"{sources.get('cert', '')}; it must be signed by a CA the scheduler trusts")
    # Dask's own words when a tls:// client meets a plain tcp scheduler
    hint = ("; the scheduler may be listening on plain tcp: a tls:// scheduler is started with "
            "dask scheduler --protocol tls and its --tls-ca-file, --tls-cert and --tls-key"
            if connection.scheme == "tls" and isinstance(exc, ValueError) else "")
    return InterchangeError(f"cannot reach the Dask scheduler at {address}: {exc}{hint}")
