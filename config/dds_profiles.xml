<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS profiles of the stack (Fast DDS 2.9 XML). Every topic of config/topics.yaml names a family;
  writers use "<family>.writer", readers "<family>.reader". A variant (ASCENTO_QOS_VARIANT, or the
  qos-variant option of a node) takes "<family>.V.writer" / "<family>.V.reader" where they exist:
    rt        Deadline (50 ms) and Liveliness (1 s) on the control path, for real time and
              hardware (in lockstep, staleness is counted in sim steps instead, see
              ARCHITECTURE.md). Writers offer what readers request, so a variant is chosen for a
              whole deployment (the launcher sets it for every process), never per process;
    ds        data-sharing on the control path (for comparison, see below);
    reliable  a reliable control path: the lockstep simulation's deployments. There every sample
              is one step of the loop and a lost one would stall the run (it did, once in a CI
              run with best effort under load), so lockstep pays the ~2x lower step rate. Its
              writers keep 64 samples, the recorder's reader history: a KEEP_LAST writer drops
              the oldest sample unacknowledged once its history is full, and with 4 a recorder
              starved of CPU for a few steps (two lockstep runs beside a build on 2 cores) lost
              samples, failing the scenario's "recording complete".

  control:   the 1 kHz control path: best effort, latest values, synchronous publication (no
             extra thread hop). A control sample is superseded 1 ms later, so a retransmission is
             worth nothing, and reliability cost 70 us of the round trip here (bench_hop_latency:
             framework ping-pong p50 about 110 us reliable, 30-45 us best effort). A best-effort
             writer never waits for a slow or paused reader. Data-sharing is off: with it, a
             reader stopped (SIGSTOP, a debugger) while holding the notification mutex of its
             shared segment made writers throw "Interprocess mutex timeout" and kept the reader
             from shutting down (2 runs in 5 of framework_dds_functional_test).
  command:   operator and harness commands: reliable, a short history.
  state:     latest-value topics (mode, jump parameters, goal): reliable, transient local, so a
             late joiner gets the current value.
  event:     heartbeats, maneuver status, disturbances: reliable, a longer history.
  Reliable writers announce what they hold every 50 ms (control, command) or 100 ms (state,
  event) instead of Fast DDS's default 3 s: a reader repairs a lost datagram only after such an
  announcement, and holds back every later sample of that writer until then (in-order delivery),
  so with 3 s one datagram dropped by a full socket buffer on a loaded machine (seen: 22 in one
  console test beside four busy loops) could silence the operator's commands or a node's
  heartbeats for up to 3 s.
  telemetry: downsampled copies "tm/<name>" for remote readers on WiFi: best effort, latest only.
  Reliable writers block for at most 1 ms (max_blocking_time) and then drop the sample.

  Participants: "ascento.participant" (default) uses UDPv4 only: on this 2-core machine loopback
  UDP measured a lower hop latency than Fast DDS's shared-memory transport (p50 about 30 us against
  45 us, best effort), and leaves nothing in /dev/shm when a process is killed.
  "ascento.participant.shm" keeps Fast DDS's builtin transports (shared memory plus UDPv4).
  Discovery variants (initial peers, discovery server) are in the deployments' own XML files.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ascento.udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="ascento.participant">
      <rtps>
        <name>ascento</name>
        <userTransports><transport_id>ascento.udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <participant profile_name="ascento.participant.shm">
      <rtps>
        <name>ascento</name>
      </rtps>
    </participant>

    <!-- control -->
    <data_writer profile_name="control.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="control.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="control.rt.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <!-- 50 ms: 50 periods of the 1 kHz topics, 5 of the ToF. -->
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="control.rt.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <!-- 50 ms: 50 periods of the 1 kHz topics, 5 of the ToF. -->
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
    <data_writer profile_name="control.ds.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="control.ds.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="control.reliable.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="control.reliable.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- command -->
    <data_writer profile_name="command.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="command.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- state -->
    <data_writer profile_name="state.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="state.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- event -->
    <data_writer profile_name="event.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="event.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- telemetry -->
    <data_writer profile_name="telemetry.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="telemetry.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
