# The default run (deploy/scenarios/default.yaml) with the example FMU
# (aar_sensor_law.fmu, this folder's README.md) flying in the sensor's place. The FMU is
# the sensor's law without noise, so this run is the default run with
# receivers[0].sensor.pixel_sigma: 0, bit for bit (tests/fmu).
#   deploy/aar build && deploy/aar run deploy/examples/fmu/sensor-fmu.yaml
# The path of the FMU is relative to this file: the default build folder's copy.
name: default-sensor-fmu
description: default run, the sensor replaced by the FMI 2.0 FMU of its noise-free law
seed: 1
run: {window_steps: 8, dt_s: 0.01, duration_s: 260}
atmosphere:
  turbulence: {level: small}
  wake: {enabled: true}
tanker:
  speed_mps: 120
  altitude_m: 3000
  bow_wave: true
  drogues: [{id: 1}]
receivers:
  - id: 1
    drogue: 1
    model: f16
    maneuverability: high
    guidance: {strategy: 2, attempts: 5, initial_value: false, kp: [0.5, 0.5, 0.5], drogue_tracker: true}
    sensor:
      rate_hz: 30          # still read by the guidance's drogue tracker: keep it the FMU's rate
      fmu: ../../../build/fmu/aar_sensor_law.fmu
      inputs:              # FMU input: topic field (key: this receiver, its drogue for DrogueState)
        probe_x: ReceiverState.probe_d.x
        probe_y: ReceiverState.probe_d.y
        probe_z: ReceiverState.probe_d.z
        drogue_x: DrogueState.position_d.x
        drogue_y: DrogueState.position_d.y
        drogue_z: DrogueState.position_d.z
      outputs:             # FMU output: field of the RelativeMeasurement it publishes
        valid: RelativeMeasurement.valid
        fresh: RelativeMeasurement.fresh
        measured_time: RelativeMeasurement.measured_time
        relative_x: RelativeMeasurement.relative_d.x
        relative_y: RelativeMeasurement.relative_d.y
        relative_z: RelativeMeasurement.relative_d.z
        sigma_x: RelativeMeasurement.sigma_d.x
        sigma_y: RelativeMeasurement.sigma_d.y
        sigma_z: RelativeMeasurement.sigma_d.z
        nav_probe_x: RelativeMeasurement.probe_d.x
        nav_probe_y: RelativeMeasurement.probe_d.y
        nav_probe_z: RelativeMeasurement.probe_d.z
        nav_drogue_x: RelativeMeasurement.drogue_d.x
        nav_drogue_y: RelativeMeasurement.drogue_d.y
        nav_drogue_z: RelativeMeasurement.drogue_d.z
      parameters:          # the native sensor's defaults (schema receivers[].sensor)
        rate_hz: 30
        latency_s: 0.05
        hold_s: 0.2
        camera_setback_m: 1.36
        min_range_m: 0.3
        max_range_m: 50
        fov_deg: 90
