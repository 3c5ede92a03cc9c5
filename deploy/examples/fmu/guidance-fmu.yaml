# A guidance law as an FMU: the example FMU aar_standby_law (this folder's README.md) in
# the guidance's place takes the probe of the reduced receiver from its start 8 m behind
# the drogue to a standby point 5 m behind it (first order, 3 s) and holds it; the native
# sensor still runs. No docking attempts: an FMU in the guidance's place produces the
# GuidanceCommand only (no DockingEvent, events-1.jsonl, history-1.csv, offset store).
#   deploy/aar run deploy/examples/fmu/guidance-fmu.yaml --in-process
name: guidance-fmu
description: reduced receiver, the guidance replaced by a standby-and-hold FMI 2.0 FMU
seed: 3
run: {dt_s: 0.01, duration_s: 30}
atmosphere:
  turbulence: {level: light}
  wake: {enabled: true}
tanker: {speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{id: 1}]}
receivers:
  - id: 1
    drogue: 1
    model: reduced
    maneuverability: high
    start_d_m: [-8, 0, 0]
    guidance:
      fmu: ../../../build/fmu/aar_standby_law.fmu
      inputs: {probe_x: ReceiverState.probe_d.x, probe_y: ReceiverState.probe_d.y, probe_z: ReceiverState.probe_d.z}
      outputs:
        ref_x: GuidanceCommand.probe_reference_d.x
        ref_y: GuidanceCommand.probe_reference_d.y
        ref_z: GuidanceCommand.probe_reference_d.z
        vel_x: GuidanceCommand.probe_velocity_reference_d.x
        vel_y: GuidanceCommand.probe_velocity_reference_d.y
        vel_z: GuidanceCommand.probe_velocity_reference_d.z
        phase: GuidanceCommand.phase
        attempt: GuidanceCommand.attempt
      parameters: {standby_x: -5, standby_y: 0, standby_z: 0, tau_s: 3}
