#!/usr/bin/python3
"""`deploy/aar certs DIR [--scenario FILE]`: DDS Security material for one run.

Makes, with Debian's openssl command line (OpenSSL 3):
  DIR/ca.pem, DIR/ca.key        the run's CA (ECDSA P-256, self-signed). It is both the
                                identity CA (PKI-DH) and the permissions CA. Keep ca.key
                                away from the participants' hosts.
  DIR/crl.pem                   the CA's revocation list (--revoke NAME adds to it)
  DIR/governance.xml/.p7s       domain governance, S/MIME-signed by the CA: no
                                unauthenticated participant, join access control,
                                discovery/liveliness/RTPS messages, metadata and data
                                all ENCRYPTed (AES-GCM-GMAC), read/write access control
                                (--protection payload: RTPS messages and metadata not)
  DIR/participants/NAME/        per roster participant (aar-scenario FILE --json):
      key.pem, cert.pem         identity (subject CN=NAME,O=aarsim) signed by the CA
      permissions.xml/.p7s      S/MIME-signed grant: publish only the role's outputs,
                                subscribe only its inputs (idl/PROTOCOL.md)
  DIR/roster.json               the roster the material was made for

Formats: OMG DDS-SECURITY 1.1, sections 9.3 (PKI-DH) and 9.4 (governance and
permissions XML, S/MIME signed); Fast DDS 2.x security docs ("Access control plugin",
"Signing documents": `openssl smime -sign -text`).

More:
  --issue NAME --role ROLE [--not-before T] [--not-after T]
        add (or replace) one identity signed by DIR's CA, e.g. a participant added
        later, or an expired one for tests (T: YYYYMMDDHHMMSSZ, UTC)
  --revoke NAME   revoke NAME's certificate and rewrite DIR/crl.pem
"""
import argparse
import datetime as dt
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIO = ROOT / "deploy" / "scenarios" / "default.yaml"

# Topics per role (idl/PROTOCOL.md "Topics" and "Inputs each role waits for"): (publish, subscribe).
LOCKSTEP_PUB = ["aar/Join", "aar/StepDone"]
# Every participant reads the Joins (who is who: the owner of every topic and key).
LOCKSTEP_SUB = ["aar/Tick", "aar/Join"]
DATA_TOPICS = ["aar/WindSample", "aar/TankerState", "aar/DrogueState", "aar/ReceiverState",
               "aar/RelativeMeasurement", "aar/GuidanceCommand", "aar/DockingEvent"]
ROLES = {
    "time_master": (["aar/Tick", "aar/Join"], ["aar/Join", "aar/StepDone"]),
    "atmosphere": (LOCKSTEP_PUB + ["aar/WindSample"],
                   LOCKSTEP_SUB + ["aar/TankerState", "aar/DrogueState", "aar/ReceiverState"]),
    "tanker": (LOCKSTEP_PUB + ["aar/TankerState", "aar/DrogueState"],
               LOCKSTEP_SUB + ["aar/WindSample", "aar/ReceiverState"]),
    "receiver": (LOCKSTEP_PUB + ["aar/ReceiverState"],
                 LOCKSTEP_SUB + ["aar/WindSample", "aar/GuidanceCommand", "aar/DrogueState"]),
    "sensor": (LOCKSTEP_PUB + ["aar/RelativeMeasurement"], LOCKSTEP_SUB + ["aar/DrogueState", "aar/ReceiverState"]),
    # The guidance reads its receiver's state too (the envelope check, issue 16).
    "guidance": (LOCKSTEP_PUB + ["aar/GuidanceCommand", "aar/DockingEvent"],
                 LOCKSTEP_SUB + ["aar/RelativeMeasurement", "aar/ReceiverState"]),
    "test": (LOCKSTEP_PUB + ["aar/TestSignal"], LOCKSTEP_SUB + ["aar/TestSignal"]),
    # The recorder reads everything (its side participant too), writes only the lockstep replies.
    "recorder": (LOCKSTEP_PUB, ["aar/*"]),
    # Replay publishes recorded data topics in place of their producers.
    "replay": (LOCKSTEP_PUB + DATA_TOPICS, LOCKSTEP_SUB),
    # The viewer (services/viewer) is not on the roster: it reads what the page draws and
    # may publish nothing at all (not even a Join).
    "viewer": ([], ["aar/TankerState", "aar/DrogueState", "aar/ReceiverState", "aar/GuidanceCommand",
                    "aar/DockingEvent"]),
}
# Identities made beside the roster's: the read-only viewer (deploy/aar run --view).
EXTRA = [("viewer", "viewer")]
DOMAINS = (0, 232)  # every domain a scenario may use (run.domain range)


def die(msg):
    print(f"aar certs: {msg}", file=sys.stderr)
    sys.exit(2)


def ssl(*args, cwd=None, input=None):
    r = subprocess.run(["openssl", *args], cwd=cwd, input=input, capture_output=True, text=True)
    if r.returncode != 0:
        die(f"openssl {' '.join(args[:2])} failed: {r.stderr.strip()}")
    return r.stdout


def ca_config(d: Path) -> Path:
    """Minimal `openssl ca` setup (database for serials and revocation)."""
    c = d / "ca"
    c.mkdir(parents=True, exist_ok=True)
    for f, text in (("index.txt", ""), ("serial", "1000\n"), ("crlnumber", "1000\n"), ("index.txt.attr", "unique_subject = no\n")):
        if not (c / f).exists():
            (c / f).write_text(text)
    cnf = c / "openssl.cnf"
    cnf.write_text(f"""[ ca ]
default_ca = aar_ca
[ aar_ca ]
dir = {c}
database = $dir/index.txt
serial = $dir/serial
crlnumber = $dir/crlnumber
new_certs_dir = $dir
certificate = {d / 'ca.pem'}
private_key = {d / 'ca.key'}
default_md = sha256
default_crl_days = 3650
unique_subject = no
policy = aar_policy
copy_extensions = none
x509_extensions = aar_identity
[ aar_policy ]
organizationName = supplied
commonName = supplied
[ aar_identity ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
""")
    return cnf


def make_ca(d: Path, days: int, label: str):
    ssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", str(d / "ca.key"))
    os.chmod(d / "ca.key", 0o600)
    ssl("req", "-x509", "-new", "-sha256", "-key", str(d / "ca.key"), "-days", str(days),
        "-subj", f"/O=aarsim/CN=aarsim run CA {label}", "-out", str(d / "ca.pem"),
        "-addext", "basicConstraints=critical,CA:TRUE", "-addext", "keyUsage=critical,digitalSignature,keyCertSign,cRLSign")
    cnf = ca_config(d)
    ssl("ca", "-config", str(cnf), "-gencrl", "-batch", "-out", str(d / "crl.pem"))


def smime_sign(d: Path, xml: Path, out: Path):
    ssl("smime", "-sign", "-text", "-in", str(xml), "-out", str(out), "-signer", str(d / "ca.pem"),
        "-inkey", str(d / "ca.key"))


def governance_xml(protection="full"):
    # full: every RTPS message, every submessage and every payload ENCRYPTed;
    # payload: only the payloads (and the secure discovery/liveliness channels).
    rtps, meta = ("ENCRYPT", "ENCRYPT") if protection == "full" else ("NONE", "NONE")
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- aarsim run governance (OMG DDS-SECURITY 1.1, 9.4.1.2), protection "{protection}":
     authenticated and permitted participants only; the discovery and liveliness channels
     and the payloads of every topic encrypted (AES-GCM-GMAC); with "full" also every RTPS
     message and every submessage (metadata). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>{DOMAINS[0]}</min><max>{DOMAINS[1]}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>{rtps}</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{meta}</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def xml_time(openssl_date: str) -> str:
    """'Jan  2 00:00:00 2020 GMT' (openssl x509 -dates) -> '2020-01-02T00:00:00'."""
    t = dt.datetime.strptime(" ".join(openssl_date.replace(" GMT", "").split()), "%b %d %H:%M:%S %Y")
    return t.strftime("%Y-%m-%dT%H:%M:%S")


def permissions_xml(name, subject, not_before, not_after, pub, sub):
    def topics(ts):
        return "".join(f"\n            <topic>{t}</topic>" for t in ts)
    # A participant that may publish nothing has no publish rule (default DENY).
    publish = f"""        <publish>
          <topics>{topics(pub)}
          </topics>
        </publish>
""" if pub else ""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Permissions of aarsim participant '{name}' (OMG DDS-SECURITY 1.1, 9.4.1.3). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{name}">
      <subject_name>{subject}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>{DOMAINS[0]}</min><max>{DOMAINS[1]}</max></id_range></domains>
{publish}        <subscribe>
          <topics>{topics(sub)}
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def issue(d: Path, name: str, role: str, days: int, not_before=None, not_after=None):
    if role not in ROLES:
        die(f"participant '{name}': unknown role '{role}' (known: {', '.join(sorted(ROLES))})")
    if not (d / "ca.key").exists():
        die(f"{d} holds no CA (ca.key): make the material first with `deploy/aar certs {d} --scenario FILE`")
    p = d / "participants" / name
    p.mkdir(parents=True, exist_ok=True)
    cnf = ca_config(d)
    ssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", str(p / "key.pem"))
    os.chmod(p / "key.pem", 0o600)
    ssl("req", "-new", "-sha256", "-key", str(p / "key.pem"), "-subj", f"/O=aarsim/CN={name}", "-out", str(p / "req.csr"))
    dates = (["-startdate", not_before] if not_before else []) + (["-enddate", not_after] if not_after else ["-days", str(days)])
    ssl("ca", "-config", str(cnf), "-batch", "-notext", "-in", str(p / "req.csr"), "-out", str(p / "cert.pem"), *dates)
    (p / "req.csr").unlink()
    subject = ssl("x509", "-in", str(p / "cert.pem"), "-noout", "-subject", "-nameopt", "RFC2253").strip()
    subject = subject.split("=", 1)[1].strip() if subject.startswith("subject") else subject
    out = ssl("x509", "-in", str(p / "cert.pem"), "-noout", "-startdate", "-enddate")
    d8 = dict(line.split("=", 1) for line in out.strip().splitlines())
    pub, sub = ROLES[role]
    (p / "permissions.xml").write_text(permissions_xml(name, subject, xml_time(d8["notBefore"]),
                                                       xml_time(d8["notAfter"]), pub, sub))
    smime_sign(d, p / "permissions.xml", p / "permissions.p7s")
    (p / "role").write_text(role + "\n")


def revoke(d: Path, name: str):
    cert = d / "participants" / name / "cert.pem"
    if not cert.exists():
        die(f"no certificate {cert} to revoke")
    cnf = ca_config(d)
    ssl("ca", "-config", str(cnf), "-revoke", str(cert), "-batch")
    ssl("ca", "-config", str(cnf), "-gencrl", "-batch", "-out", str(d / "crl.pem"))


def roster_of(build, scenario):
    exe = Path(build) / "bin" / "aar-scenario"
    if not exe.exists():
        die(f"{exe} is not built (deploy/aar build)")
    r = subprocess.run([str(exe), str(scenario), "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        die(f"{scenario}: {r.stderr.strip() or r.stdout.strip()}")
    return json.loads(r.stdout)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="aar certs", description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("dir", help="folder for the run's material (created)")
    ap.add_argument("--scenario", default=str(DEFAULT_SCENARIO), help="scenario whose roster gets identities")
    ap.add_argument("--build", default=str(ROOT / "build"), help="build folder (for bin/aar-scenario)")
    ap.add_argument("--days", type=int, default=365, help="validity of the CA and identities")
    ap.add_argument("--force", action="store_true", help="replace existing material in DIR")
    ap.add_argument("--protection", choices=["full", "payload"], default="full",
                    help="full: RTPS messages, submessages and payloads encrypted; payload: payloads only "
                         "(cheaper; authentication and access control the same)")
    ap.add_argument("--issue", metavar="NAME", help="add one identity signed by DIR's CA")
    ap.add_argument("--role", help="role of --issue NAME (permissions)")
    ap.add_argument("--not-before", help="start of --issue validity, YYYYMMDDHHMMSSZ (UTC)")
    ap.add_argument("--not-after", help="end of --issue validity, YYYYMMDDHHMMSSZ (UTC)")
    ap.add_argument("--revoke", metavar="NAME", help="revoke NAME's certificate (rewrites crl.pem)")
    a = ap.parse_args(argv)
    if not shutil.which("openssl"):
        die("the openssl command is missing (Debian package openssl)")
    d = Path(a.dir).resolve()

    if a.issue:
        if not a.role:
            die("--issue needs --role")
        issue(d, a.issue, a.role, a.days, a.not_before, a.not_after)
        print(f"aar certs: issued {d / 'participants' / a.issue} (role {a.role})")
        return 0
    if a.revoke:
        revoke(d, a.revoke)
        print(f"aar certs: revoked {a.revoke}; {d / 'crl.pem'} rewritten")
        return 0

    info = roster_of(a.build, a.scenario)
    if (d / "ca.pem").exists() and not a.force:
        die(f"{d} already holds material (ca.pem); use --force to replace it, or another folder")
    if d.exists() and a.force:
        for sub in ("participants", "ca"):
            shutil.rmtree(d / sub, ignore_errors=True)
    d.mkdir(parents=True, exist_ok=True)
    make_ca(d, a.days, info["name"])
    (d / "governance.xml").write_text(governance_xml(a.protection))
    smime_sign(d, d / "governance.xml", d / "governance.p7s")
    for e in info["roster"]:
        issue(d, e["name"], e["role"], a.days)
    for name, role in EXTRA:
        if all(e["name"] != name for e in info["roster"]):
            issue(d, name, role, a.days)
    (d / "roster.json").write_text(json.dumps(info["roster"], indent=1) + "\n")
    names = ", ".join(e["name"] for e in info["roster"])
    print(f"aar certs: {d}: CA, governance, {len(info['roster'])} identities with permissions ({names}), "
          f"and the read-only {', '.join(n for n, r in EXTRA)}")
    print(f"aar certs: use it with `security: {{enabled: true, dir: {d}}}` in the scenario")
    return 0


if __name__ == "__main__":
    sys.exit(main())
