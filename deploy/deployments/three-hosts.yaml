# Three hosts for deploy/scenarios/multi-3.yaml (receivers 1-3): h1 runs the time master, the atmosphere
# and the Fast DDS discovery server (no multicast needed); h2 the tanker and receiver 1's
# receiver, sensor and guidance; h3 receivers 2 and 3 with their sensors and guidance.
#   one machine, three network namespaces (root):
#     deploy/aar run deploy/scenarios/multi-3.yaml --deployment deploy/deployments/three-hosts.yaml --all-hosts-netns
#   three machines (give them these addresses, or edit them), on each:
#     deploy/aar run deploy/scenarios/multi-3.yaml --deployment deploy/deployments/three-hosts.yaml --host h1|h2|h3
deployment:
  hosts:
    - {name: h1, address: 10.222.0.1}
    - {name: h2, address: 10.222.0.2}
    - {name: h3, address: 10.222.0.3}
  discovery_server: h1:11811
  default_host: h1          # time master, atmosphere, recorder (if run.recorder)
  place:
    - {participant: tanker, host: h2}
    - {participant: "*-1", host: h2}
    - {participant: "*-2", host: h3}
    - {participant: "*-3", host: h3}
