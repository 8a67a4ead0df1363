<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration for a lab network (opt-in): dashboards on other hosts subscribe to
     the rig's streams. Set NetworkInterface to the lab interface and list the peers (or allow
     multicast if the lab network permits it). Use it with CYCLONEDDS_URI=file:///path/to/it.xml
     or the dds_config setting of conelab-rigd. Never use it on a machine whose network is not
     the lab's. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
