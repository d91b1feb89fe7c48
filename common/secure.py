"""The secure set-up: a CA made for one run, a certificate per identity, and the Zenoh
configuration of the router and of every client (`wary up --secure`, compose.secure.yaml).

    python -m common.secure --out deploy/secure [--host zenoh] [--endpoint tls/zenoh:7447]

- TLS on every link, mutual: the router accepts only `tls` links and only a client whose
  certificate the run's CA signed; its certificate's common name is its identity.
- Every service is a Zenoh *client* of the router and listens on nothing, so no process can
  link to a service around the router, whose ACL sees every message.
- The ACL denies by default and allows, by identity (the certificate's common name): each
  publisher only its own topics (`PUBLISHES`), each service only its own liveliness token,
  status queryable and replies, everyone in the run reading `nav/**` and asking statuses, and
  only `TOOLS` querying `nav/<r>/trainer/train`.
- The CA's private key is never written: no identity can be added to a run once it started.

The certificates ride inside each configuration file (Zenoh's `*_base64` TLS options), so one
file is all a service needs: `NAV_ZENOH_CONFIG=<dir>/<identity>.json5`. Private keys are in
those files: they are written readable by their owner only.
"""
from __future__ import annotations

import argparse
import base64
import datetime
import ipaddress
import json
import os
from dataclasses import dataclass
from pathlib import Path

from common.options import OneLineParser

# Who may publish what (key expressions under nav/<robot>/, or absolute when they start nav/model).
PUBLISHES: dict[str, tuple[str, ...]] = {
    "sim": ("nav/*/scan", "nav/*/odom", "nav/*/collision", "nav/*/episode"),
    "policy": ("nav/*/policy",),
    "safety": ("nav/*/risk",),
    "arbiter": ("nav/*/cmd_vel",),
    "expert": ("nav/*/expert",),
    "trainer": ("nav/model",),
    "recorder": (),
}
SERVICES = tuple(PUBLISHES)
# Tools: they publish nothing. The launcher watches the run; the operator is the credential a
# trusted tool (health checks, status, training requests) is given.
TOOLS = ("launcher", "operator")
IDENTITIES = SERVICES + TOOLS
# The only identities that may ask the trainer to train.
MAY_TRAIN = ("operator",)
VALID_DAYS = 30
ALL_MESSAGES = ["put", "delete", "declare_subscriber", "declare_queryable", "query", "reply",
                "liveliness_token", "liveliness_query", "declare_liveliness_subscriber"]


def _queryables(identity: str) -> list[str]:
    keys = [f"nav/*/{identity}/status"] if identity in SERVICES else []
    return keys + (["nav/*/trainer/train"] if identity == "trainer" else [])


def access_control() -> dict:
    """The router's ACL: deny by default; rules granted per identity (one subject each)."""
    def rule(rid, messages, flow, key_exprs):
        return {"id": rid, "messages": messages, "flows": [flow], "permission": "allow", "key_exprs": key_exprs}

    rules = [
        # What the router hands out to any identity of the run; what it lets in is below.
        rule("deliver", ALL_MESSAGES, "egress", ["nav/**"]),
        rule("read", ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"], "ingress", ["nav/**"]),
        rule("ask-status", ["query"], "ingress", ["nav/*/*/status"]),
        rule("ask-training", ["query"], "ingress", ["nav/*/trainer/train"]),
    ]
    policies = []
    for identity in IDENTITIES:
        own = []
        if PUBLISHES.get(identity):
            rules.append(rule(f"{identity}-publishes", ["put", "delete"], "ingress", list(PUBLISHES[identity])))
            own.append(f"{identity}-publishes")
        if identity in SERVICES:
            rules.append(rule(f"{identity}-alive", ["liveliness_token"], "ingress", [f"nav/*/alive/{identity}"]))
            rules.append(rule(f"{identity}-answers", ["declare_queryable", "reply"], "ingress", _queryables(identity)))
            own += [f"{identity}-alive", f"{identity}-answers"]
        shared = ["deliver", "read", "ask-status"] + (["ask-training"] if identity in MAY_TRAIN else [])
        policies.append({"id": identity, "rules": shared + own, "subjects": [identity]})
    return {"enabled": True, "default_permission": "deny", "rules": rules,
            "subjects": [{"id": i, "cert_common_names": [i]} for i in IDENTITIES], "policies": policies}


@dataclass
class Credential:
    cert_pem: bytes
    key_pem: bytes


def _b64(pem: bytes) -> str:
    return base64.b64encode(pem).decode()


def _name(common_name: str):
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common_name)])


def issue(hosts: tuple[str, ...], identities: tuple[str, ...] = IDENTITIES) -> tuple[bytes, Credential, dict[str, Credential]]:
    """A fresh CA (its certificate only: the key is dropped here), the router's credential
    valid for `hosts` (names or IP addresses), and one client credential per identity."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID

    now = datetime.datetime.now(datetime.timezone.utc)
    start, end = now - datetime.timedelta(minutes=5), now + datetime.timedelta(days=VALID_DAYS)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_cert = (x509.CertificateBuilder().subject_name(_name("wary run CA")).issuer_name(_name("wary run CA"))
               .public_key(ca_key.public_key()).serial_number(x509.random_serial_number())
               .not_valid_before(start).not_valid_after(end)
               .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
               .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                            content_commitment=False, key_encipherment=False,
                                            data_encipherment=False, key_agreement=False,
                                            encipher_only=False, decipher_only=False), critical=True)
               .sign(ca_key, hashes.SHA256()))

    def leaf(common_name: str, usage, sans=()) -> Credential:
        key = ec.generate_private_key(ec.SECP256R1())
        builder = (x509.CertificateBuilder().subject_name(_name(common_name)).issuer_name(ca_cert.subject)
                   .public_key(key.public_key()).serial_number(x509.random_serial_number())
                   .not_valid_before(start).not_valid_after(end)
                   .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
                   .add_extension(x509.ExtendedKeyUsage([usage]), critical=False))
        if sans:
            builder = builder.add_extension(x509.SubjectAlternativeName(list(sans)), critical=False)
        cert = builder.sign(ca_key, hashes.SHA256())
        return Credential(cert.public_bytes(serialization.Encoding.PEM),
                          key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                            serialization.NoEncryption()))

    def san(host: str):
        try:
            return x509.IPAddress(ipaddress.ip_address(host))
        except ValueError:
            return x509.DNSName(host)

    router = leaf("router", ExtendedKeyUsageOID.SERVER_AUTH, [san(h) for h in hosts])
    clients = {i: leaf(i, ExtendedKeyUsageOID.CLIENT_AUTH) for i in identities}
    return ca_cert.public_bytes(serialization.Encoding.PEM), router, clients


def _mutual_tls(mode: str, side: str, endpoint: str, ca_pem: bytes, own: Credential) -> dict:
    """A Zenoh configuration over mutual TLS only; `side` is listen (the router) or connect."""
    return {
        "mode": mode,
        side: {"endpoints": [endpoint]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {"link": {"protocols": ["tls"], "tls": {
            "root_ca_certificate_base64": _b64(ca_pem),
            f"{side}_certificate_base64": _b64(own.cert_pem),
            f"{side}_private_key_base64": _b64(own.key_pem),
            "enable_mtls": True}}},
    }


def router_config(listen: str, ca_pem: bytes, router: Credential) -> dict:
    """The router's Zenoh configuration: TLS only, mutual, and the ACL."""
    return {**_mutual_tls("router", "listen", listen, ca_pem, router), "access_control": access_control()}


def client_config(connect: str, ca_pem: bytes, own: Credential) -> dict:
    """One identity's configuration: a client of the router at `connect`, over mutual TLS."""
    return _mutual_tls("client", "connect", connect, ca_pem, own)


def _write_private(path: Path, text: str) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(text)


def write_setup(out: Path, listen: str, connect: str, hosts: tuple[str, ...]) -> dict[str, Path]:
    """Issue the credentials and write router.json5, <identity>.json5 and ca.pem into `out`;
    the paths written, by identity ('router' included)."""
    out.mkdir(parents=True, exist_ok=True)
    os.chmod(out, 0o700)
    ca_pem, router, clients = issue(hosts)
    (out / "ca.pem").write_bytes(ca_pem)
    paths = {"router": out / "router.json5"}
    _write_private(paths["router"], json.dumps(router_config(listen, ca_pem, router), indent=2))
    for identity, cred in clients.items():
        paths[identity] = out / f"{identity}.json5"
        _write_private(paths[identity], json.dumps(client_config(connect, ca_pem, cred), indent=2))
    return paths


def main(argv=None) -> None:
    ap = OneLineParser(prog="python -m common.secure", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="folder for router.json5, one <identity>.json5 each, ca.pem")
    ap.add_argument("--host", action="append", default=None,
                    help="a name or address the router is reached by, in its certificate; repeatable "
                         "(default: zenoh, compose's service name)")
    ap.add_argument("--listen", default="tls/0.0.0.0:7447", help="the router's endpoint (default tls/0.0.0.0:7447)")
    ap.add_argument("--endpoint", default="tls/zenoh:7447",
                    help="the endpoint clients connect to; its host must be a --host (default tls/zenoh:7447)")
    args = ap.parse_args(argv)
    hosts = tuple(args.host or ["zenoh"])
    if not args.endpoint.startswith("tls/") or not args.listen.startswith("tls/"):
        raise SystemExit("error: --listen and --endpoint must be tls/HOST:PORT endpoints (the router takes TLS only)")
    host = args.endpoint[4:].rsplit(":", 1)[0].strip("[]")
    if host not in hosts:
        raise SystemExit(f"error: --endpoint's host {host!r} is not in the router's certificate: add --host {host}")
    paths = write_setup(Path(args.out), args.listen, args.endpoint, hosts)
    print(f"wrote {', '.join(p.name for p in paths.values())} and ca.pem into {args.out} "
          f"(keys inside; readable by you only)")


if __name__ == "__main__":
    main()
