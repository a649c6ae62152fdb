<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS inside containers: every interface, multicast discovery, participant
     index auto (the default 'none' makes discovery slow and lossy, DDS_NOTES). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface autodetermine="true" multicast="true"/></Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
