<?xml version="1.0" encoding="UTF-8"?>
<!-- coopnav swarm variant for Fast DDS: simple discovery over explicit unicast
     initial peers, interoperable with the Cyclone swarm variant.
     As shipped, every address is the loopback example 127.0.0.1.
     To fly: replace the interfaceWhiteList address with this vehicle's swarm
     address and add one initial peer locator per vehicle, e.g. 192.0.2.11
     (documentation range: use your swarm's real addresses).
     The participant profile must keep the name coopnav_participant. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>coopnav_udp_swarm</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>64</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="coopnav_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>coopnav_udp_swarm</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <!-- one locator per vehicle of the swarm -->
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
