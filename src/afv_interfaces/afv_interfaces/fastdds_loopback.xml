<?xml version="1.0" encoding="UTF-8"?>
<!--
  AFV Ride: Fast DDS on the loopback only (Fast DDS 2.14, rmw_fastrtps_cpp of ROS 2 Jazzy).

  Every executable, script and test of the project points FASTRTPS_DEFAULT_PROFILES_FILE
  here unless the caller has set it (afv_interfaces.executables.localhost_only), and then
  sets ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT so that rmw_fastrtps leaves this
  profile alone: its LOCALHOST mode adds a 0.0.0.0 discovery locator of its own, which
  opens sockets on 0.0.0.0 and on the host's address even with the whitelist below.

  * Transports: UDPv4 restricted to 127.0.0.1, and shared memory between processes of
    this host; the builtin transports (UDPv4 on every interface, SHM) are off.
  * Discovery: unicast only, on 127.0.0.1 (no multicast locator, so no socket bound to
    239.255.0.1). Participants find each other through the initial peers 127.0.0.1 with
    the well-known ports of participant ids 0..31 (maxInitialPeersRange; the default 4
    loses participants beyond the fourth on one domain).

  A networked graph: point FASTRTPS_DEFAULT_PROFILES_FILE at a profile of your own and
  set ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (README, "DDS on the loopback").
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>afv_loopback_udpv4</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>32</maxInitialPeersRange>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>afv_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="afv_loopback_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </initialPeersList>
      </builtin>
      <userTransports>
        <transport_id>afv_loopback_udpv4</transport_id>
        <transport_id>afv_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
