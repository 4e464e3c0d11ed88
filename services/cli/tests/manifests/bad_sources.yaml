# A source for a service that takes none: a clear error naming the vehicle and the service.
name: bad-sources
scenario: ../../../../sim/scenarios/paper/mu0_dchi70_r100.yaml
vehicles:
  - id: chief
    role: chief
    sources: {estimator: "ubx:x.ubx"}
