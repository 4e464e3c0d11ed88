<?xml version="1.0" encoding="UTF-8"?>
<!-- coopnav swarm variant for Cyclone DDS: unicast discovery over an explicit peer
     list, no multicast (radio links drop or flood it).
     As shipped, every address is the loopback example 127.0.0.1 and the interface
     is lo, so the file runs anywhere without sending traffic off the machine.
     To fly: set NetworkInterface to the swarm radio interface (e.g. wlan0) and put
     one Peer per vehicle, e.g. <Peer address="192.0.2.11"/> (192.0.2.0/24 is the
     documentation range: use your swarm's real addresses).
     Select with: coopnav <service> --dds cyclone --dds-config deploy/dds/swarm/cyclonedds.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- Radio MTUs are small: keep samples below typical fragment sizes. -->
      <MaxMessageSize>1400B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>63</MaxAutoParticipantIndex>
      <Peers>
        <!-- one entry per vehicle of the swarm -->
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
