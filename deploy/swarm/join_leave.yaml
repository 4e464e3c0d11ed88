# Deputies joining and leaving during a run: deputy2 joins at t = 20 s and leaves at
# t = 40 s of simulated time; the chief's filter goes 1 -> 2 -> 1 deputies.
name: join-leave
scenario: ../../sim/scenarios/paper/mu0_dchi70_r100.yaml
domain: 43
clock_rate: 4
duration_s: 60
restart: on-failure
monitor: true
vehicles:
  - {id: chief, role: chief, dds: cyclone}
  - {id: deputy1, role: deputy, dds: cyclone}
  - {id: deputy2, role: deputy, dds: fastdds, start_s: 20, stop_s: 40}
