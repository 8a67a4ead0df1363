<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration for conelab: loopback only, no multicast. This is the default
     that conelab-rigd, the conelab CLI, the tests and the demo use, so no DDS traffic leaves the
     machine. Unicast discovery to 127.0.0.1 bounds the participants per domain by
     MaxAutoParticipantIndex: parallel tests use different domain ids.
     For a lab network, see cyclonedds-lan.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
