<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of the launcher's local_only graphs (auv_launch/processes.py, local_env):
     shared memory and UDPv4 on the loopback interface only, no other transport. Every
     participant of the process takes it (is_default_profile). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>local_only_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>local_only_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="local_only" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>local_only_shm</transport_id>
        <transport_id>local_only_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
