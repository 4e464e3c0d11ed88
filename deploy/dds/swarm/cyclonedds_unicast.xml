<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a swarm radio network without multicast: discovery by unicast to the
     listed peers. One file for every vehicle and the ground station; edit the interface
     name and the peer addresses (one per companion computer) for your network.
     Use: coopnav <service> --dds cyclone --dds-config deploy/dds/swarm/cyclonedds_unicast.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="wlan0" priority="default" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="10.42.0.1"/>   <!-- ground station -->
        <Peer address="10.42.0.10"/>  <!-- chief -->
        <Peer address="10.42.0.11"/>  <!-- deputy1 -->
        <Peer address="10.42.0.12"/>  <!-- deputy2 -->
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
