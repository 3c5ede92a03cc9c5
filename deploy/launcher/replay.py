"""deploy/aar replay FILE [--topics T1,T2] [--replace SERVICE[,SERVICE]] [--out DIR] [--domain N]

Re-runs part of a recorded run: aar-replay publishes the recorded topics of FILE (an
aar-recorder MCAP file) back into a new federation in lockstep, stamped as recorded,
next to the live services named by --replace (e.g. guidance: a third party's guidance
against exactly the inputs of the earlier run). A recorder records the new run.

The new run's scenario is the recording's own (the effective scenario embedded as the
MCAP attachment "scenario.yaml": same name, seed and so run id, same dt and settings)
with an explicit participants: list (time master, replay, the live services, recorder).
--topics defaults to the inputs of the replaced services. After the run the outputs of
the live services are compared with the recorded ones, message by message.
The MCAP reading here is a small record scanner after the published spec
(https://mcap.dev/spec): uncompressed chunks only, as aar-recorder writes them.
"""
import struct
import sys
from pathlib import Path

import yaml

MAGIC = b"\x89MCAP0\r\n"

# What each service reads and writes (idl/PROTOCOL.md, topics table).
INPUTS = {
    "atmosphere": ["aar/TankerState", "aar/DrogueState", "aar/ReceiverState"],
    "tanker": ["aar/WindSample", "aar/ReceiverState"],
    "receiver": ["aar/WindSample", "aar/GuidanceCommand", "aar/DrogueState"],
    "sensor": ["aar/DrogueState", "aar/ReceiverState"],
    "guidance": ["aar/RelativeMeasurement"],
}
OUTPUTS = {
    "atmosphere": ["aar/WindSample"],
    "tanker": ["aar/TankerState", "aar/DrogueState"],
    "receiver": ["aar/ReceiverState"],
    "sensor": ["aar/RelativeMeasurement"],
    "guidance": ["aar/GuidanceCommand", "aar/DockingEvent"],
}


def _str(b, i):
    n = struct.unpack_from("<I", b, i)[0]
    return b[i + 4:i + 4 + n].decode("utf-8", "replace"), i + 4 + n


def scan(path):
    """(channels {id: topic}, messages [(topic, log_time, data)], attachments {name: bytes}).
    Stops at the first incomplete record (a truncated file keeps its complete chunks)."""
    b = Path(path).read_bytes()
    if not b.startswith(MAGIC):
        raise ValueError(f"{path}: not an MCAP file")
    channels, messages, attachments = {}, [], {}

    def handle(op, rec):
        if op == 0x04:  # Channel
            cid = struct.unpack_from("<H", rec, 0)[0]
            topic, _ = _str(rec, 4)
            channels[cid] = topic
        elif op == 0x05:  # Message
            cid, _seq, log_time, _pub = struct.unpack_from("<HIQQ", rec, 0)
            messages.append((channels.get(cid, "?"), log_time, bytes(rec[22:])))
        elif op == 0x06:  # Chunk
            _s, _e, usize, _crc = struct.unpack_from("<QQQI", rec, 0)
            comp, i = _str(rec, 28)
            if comp:
                raise ValueError(f"{path}: compressed chunks ({comp}) are not supported here")
            n = struct.unpack_from("<Q", rec, i)[0]
            records = rec[i + 8:i + 8 + n]
            j = 0
            while j + 9 <= len(records):
                o, ln = struct.unpack_from("<BQ", records, j)
                handle(o, records[j + 9:j + 9 + ln])
                j += 9 + ln
        elif op == 0x09:  # Attachment
            i = 16
            name, i = _str(rec, i)
            _media, i = _str(rec, i)
            n = struct.unpack_from("<Q", rec, i)[0]
            attachments[name] = bytes(rec[i + 8:i + 8 + n])

    i = len(MAGIC)
    while i + 9 <= len(b):
        op, ln = struct.unpack_from("<BQ", b, i)
        if i + 9 + ln > len(b) or op in (0x0F, 0x02):  # truncated, DataEnd or Footer
            break
        handle(op, memoryview(b)[i + 9:i + 9 + ln].tobytes())
        i += 9 + ln
    return channels, messages, attachments


def _by_time(messages, topics):
    out = {}
    for topic, t, data in messages:
        if topic in topics:
            out.setdefault((topic, t), []).append(data)
    return {k: sorted(v) for k, v in out.items()}


def run(build, file, topics, replace, out_dir, domain, run_one):
    file = Path(file).resolve()
    try:
        _, recorded, attachments = scan(file)
    except (OSError, ValueError, struct.error) as e:
        print(f"aar replay: {e}", file=sys.stderr)
        return 2
    if "scenario.yaml" not in attachments:
        print(f"aar replay: {file} has no scenario.yaml attachment (not written by aar-recorder?)", file=sys.stderr)
        return 2
    sc = yaml.safe_load(attachments["scenario.yaml"].decode("utf-8"))
    live = [s.strip() for s in (replace or "").split(",") if s.strip()]
    for s in live:
        if s not in INPUTS:
            print(f"aar replay: --replace {s}: not a service (one of {', '.join(INPUTS)})", file=sys.stderr)
            return 2
    produced = {t for s in live for t in OUTPUTS[s]}
    if topics:
        tl = [t.strip() if t.strip().startswith("aar/") else "aar/" + t.strip() for t in topics.split(",") if t.strip()]
    else:
        tl = sorted({t for s in live for t in INPUTS[s]} - produced)
    if not tl:
        print("aar replay: nothing to replay: give --topics (e.g. aar/RelativeMeasurement) or --replace SERVICE",
              file=sys.stderr)
        return 2
    clash = sorted(set(tl) & produced)
    if clash:
        print(f"aar replay: {', '.join(clash)} would have two writers (replayed and live): drop it from --topics",
              file=sys.stderr)
        return 2
    in_file = {t for t, _, _ in recorded}
    missing = [t for t in tl if t not in in_file]
    if missing:
        print(f"aar replay: {file} holds no {', '.join(missing)} (recorded: {', '.join(sorted(in_file))})",
              file=sys.stderr)
        return 2

    receivers = [r["id"] for r in sc.get("receivers", [])]
    parts = [{"name": "replay", "role": "replay"}]
    for s in live:
        if s in ("atmosphere", "tanker"):
            parts.append({"name": s, "role": s})
        else:
            parts += [{"name": f"{s}-{rid}", "role": s, "vehicle_id": rid} for rid in receivers]
    parts.append({"name": "recorder", "role": "recorder"})
    sc["participants"] = parts
    rec = sc.setdefault("recorder", {})
    rec.update({"file": "recording.mcap", "topics": "", "replay_file": str(file), "replay_topics": ",".join(tl)})
    for r in sc.get("receivers", []):
        # Do not overwrite the original run's learned-offset store.
        r.setdefault("guidance", {})["store_save"] = False
    if domain is not None:
        sc.setdefault("run", {})["domain"] = domain

    import datetime
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    root = Path(__file__).resolve().parents[2]
    run_dir = Path(out_dir) if out_dir else root / "results" / f"{sc.get('name', 'run')}-replay-{stamp}"
    run_dir.mkdir(parents=True, exist_ok=True)
    scen = run_dir / "replay_scenario.yaml"
    scen.write_text(yaml.safe_dump(sc, sort_keys=False))
    print(f"aar replay: {', '.join(tl)} from {file} with live {', '.join(live) or '(none)'}; run folder {run_dir}",
          file=sys.stderr)
    code, run_dir, _ = run_one(build, scen, run_dir, domain, plots=False)
    if code != 0:
        return code
    if produced:
        _, again, _ = scan(run_dir / "recording.mcap")
        a, b = _by_time(recorded, produced), _by_time(again, produced)
        same = sum(1 for k, v in a.items() if b.get(k) == v)
        print(f"aar replay: outputs of {', '.join(live)}: {same} of {len(a)} recorded (topic, time) groups "
              f"identical bit for bit ({len(b)} in the new run)", file=sys.stderr)
    return 0
