# The paper's (mu = 0, delta-chi = 70 deg, r = 100 m) case live on loopback: a chief and two
# deputies, every service its own process and DDS participant. Mixed vendors: Cyclone DDS
# chief, Fast DDS deputies. Run: coopnav launch deploy/swarm/paper_mu0_dchi70_r100.yaml
name: paper-mu0-dchi70-r100
scenario: ../../sim/scenarios/paper/mu0_dchi70_r100.yaml   # relative to this file
domain: 42
clock_rate: 10          # simulated seconds per wall second
restart: on-failure     # never | on-failure | always
max_restarts: 3
monitor: true           # the ground station's table in the launcher's output
vehicles:
  - id: chief
    role: chief
    dds: cyclone
    services: [sensors, gnss, vision, estimator]   # gnss runs --cdgnss on the chief: RTKLIB on the deputies' gnss/raw
    # The evaluator beside the estimator: truth scoring and the non-cooperative filter (simulation only).
    args: {estimator: ["--evaluate"]}
  - id: deputy1
    role: deputy
    dds: fastdds
    services: [gnss]
  - id: deputy2
    role: deputy
    dds: fastdds
    services: [gnss]
