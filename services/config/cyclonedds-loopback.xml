<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration for single-host runs (tests, CI, benchmarks, demos):
     loopback only, unicast discovery to 127.0.0.1, large datagrams for megabyte images.
     Use: export CYCLONEDDS_URI=file://$PWD/services/config/cyclonedds-loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- Loopback MTU is 64 KiB: send a 1 MB 500x500 32FC1 image as ~16 datagrams instead of
           ~780 fragments of the 1344 B default, which keeps reliable delivery fast. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <!-- 0.10's default "none" picks random unicast ports that no unicast peer can find. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Every process (services, replay, tests, ros2 tools) takes one index per domain. -->
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Ask for 4 MB socket buffers (the kernel caps at net.core.rmem_max); accept less. -->
      <SocketReceiveBufferSize max="4MB"/>
      <!-- Room for a few unacknowledged megabyte images per writer before write() blocks. -->
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
