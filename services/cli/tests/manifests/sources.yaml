# Per-vehicle receiver and frame sources and extra arguments, checked with `coopnav launch --dry-run`.
name: sources-dry-run
scenario: ../../../../sim/scenarios/paper/mu0_dchi70_r100.yaml
domain: 0
vehicles:
  - id: chief
    role: chief
    services: [sensors, gnss, vision, estimator]
    sources: {gnss: "rinex:absent_chief.obs,absent.nav", vision: "images:."}
    args: {gnss: ["--replay-speed", "0"]}
  - id: deputy1
    role: deputy
    dds: fastdds
    sources: {gnss: "tcp:127.0.0.1:5000"}
    args: {gnss: ["--format", "ubx"]}
