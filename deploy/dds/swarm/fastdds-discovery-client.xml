<?xml version="1.0" encoding="UTF-8"?>
<!-- coopnav swarm variant for Fast DDS: discovery through a Fast DDS discovery
     server (fastdds-discovery-server.xml, or Debian's fast-discovery-server -i 0
     -l ADDRESS -p 11811). Discovery traffic grows linearly with the swarm instead
     of quadratically. Fast DDS only: Cyclone participants do not speak the
     discovery-server protocol; mixed swarms use the explicit-peer variants.
     As shipped, the server is the loopback example 127.0.0.1:11811; to fly, put
     the ground station's or chief's address (e.g. 192.0.2.1, documentation range). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>coopnav_udp_swarm</transport_id>
        <type>UDPv4</type>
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
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- the server's GUID prefix (fast-discovery-server -i 0 uses this one) -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
