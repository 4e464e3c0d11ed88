<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS on a swarm network: every vehicle is a discovery-server client of the
     ground station (10.42.0.1:11811), so no multicast is needed and a deputy that joins
     late is announced to everyone by the server. Start the server on the ground station
     with: fastdds discovery -i 0 -l 10.42.0.1 -p 11811
     Use: coopnav <service> --dds fastdds --dds-config deploy/dds/swarm/fastdds_discovery_client.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="coopnav_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.42.0.1</address>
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
