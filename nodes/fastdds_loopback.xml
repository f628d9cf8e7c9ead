<?xml version="1.0" encoding="UTF-8" ?>
<!--
  spacecraft_sim's Fast DDS participant profile (nodes/domain.py puts every run's processes on it):
  UDPv4 on the loopback interface only, no shared memory, no multicast.

  Why a profile and not ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: with that setting rmw_fastrtps
  (Jazzy, Fast DDS 2.14) opens Fast DDS's shared-memory transport whatever FASTDDS_BUILTIN_TRANSPORTS
  or a profile's useBuiltinTransports say, and a killed process leaves its segments and port locks
  in /dev/shm.  Here discovery is unicast to 127.0.0.1: the metatraffic unicast locator keeps Fast
  DDS from opening its default multicast locator, and the initial peers reach participant ids
  0..31 of the domain on this host (the default range of 4 loses participants in a process-per-node
  run; 32 fits every port of domain 232, the highest the runner hands out).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>spacecraft_sim_loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      <maxInitialPeersRange>32</maxInitialPeersRange>
      <!-- 4 MiB socket buffers (Linux's default cap, net.core.[rw]mem_max): a window message is
           ~130 kB, fragmented over UDP; with the 212 kB default buffers the process-per-node layout
           stepped at a third of its speed over shared memory, with these at about the same. -->
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="spacecraft_sim_loopback" is_default_profile="true">
    <rtps>
      <builtin>
        <!-- Unicast discovery has no multicast to fall back on: 20 initial announcements 0.1 s apart
             and one every 0.5 s after (default: 5, then every 3 s).  With the defaults a
             process-per-node run of 60 s sometimes ended before the recorder had discovered
             one of the torque nodes (1 run in 3, measured; 0 in 8 with these). -->
        <discovery_config>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          <initialAnnouncements><count>20</count><period><sec>0</sec><nanosec>100000000</nanosec></period></initialAnnouncements>
        </discovery_config>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <userTransports><transport_id>spacecraft_sim_loopback_udp</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
