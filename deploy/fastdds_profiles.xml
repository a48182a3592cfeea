<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 participant profiles for dtd3 (docs/QOS.md). Select one with
    --set transport.profiles_file=deploy/fastdds_profiles.xml --set transport.participant_profile=udp
  or export FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds_profiles.xml.
  Without a file, dtd3 builds the same "shm" / "udp" profiles in code.
  Sizes from the project's measured notes: 16 MB shared-memory segments with
  2 MB messages (1 MB weights travel unfragmented); 4 MB UDP socket buffers
  (the kernel's rmem_max/wmem_max must allow them).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>dtd3_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <maxMessageSize>2097152</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>dtd3_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Every process on one host. -->
    <participant profile_name="shm">
      <rtps>
        <builtin>
          <!-- As the built-in profiles: announce often while peers start, then every second. -->
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>20</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>dtd3_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Processes on several hosts (multicast discovery on the LAN). -->
    <participant profile_name="udp">
      <rtps>
        <builtin>
          <!-- As the built-in profiles: announce often while peers start, then every second. -->
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>20</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <userTransports>
          <transport_id>dtd3_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Processes on several hosts without multicast between them: the "udp"
         profile as a client of one Fast DDS discovery server, started on
         host 10.0.0.1 with
           fastdds discovery -i 0 -l 10.0.0.1 -p 11811
         (server id 0 has the GUID prefix below; id i has 44.53.0i....).
         Edit the address, or keep this profile and set
         transport.discovery_server=IP:PORT, which replaces the list
         (docs/MULTIHOST.md). -->
    <participant profile_name="udp_ds">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <userTransports>
          <transport_id>dtd3_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Both: shared memory to local peers, UDP to remote ones. -->
    <participant profile_name="shm_udp">
      <rtps>
        <builtin>
          <!-- As the built-in profiles: announce often while peers start, then every second. -->
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>20</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <userTransports>
          <transport_id>dtd3_shm</transport_id>
          <transport_id>dtd3_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
