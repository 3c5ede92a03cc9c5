# Everything on this machine, discovery through a Fast DDS discovery server on loopback
# instead of multicast (networks or containers without multicast):
#   deploy/aar run deploy/scenarios/multi-3.yaml --deployment deploy/deployments/one-host-discovery.yaml
deployment:
  hosts:
    - {name: h1, address: 127.0.0.1}
  discovery_server: h1:11811
