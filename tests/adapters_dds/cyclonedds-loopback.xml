<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for the tests and benchmarks: loopback only (interface lo), no multicast, discovery
     by unicast to 127.0.0.1 (participant indices 0..119 probed, so parallel ctest processes all
     find a port). CTest sets CYCLONEDDS_URI to this file; the test helper sets the same inline. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>119</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
