<?xml version="1.0" encoding="UTF-8"?>
<!-- coopnav default: Cyclone DDS on the loopback interface only.
     No multicast on lo, so discovery uses unicast to 127.0.0.1 over a range of
     participant indices; MaxAutoParticipantIndex is raised because at the
     default (9) participants beyond the tenth on one machine fail to start. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>63</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
