<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS profiles of the stack (Fast DDS 2.9 XML). Every topic of config/topics.yaml names a family;
  writers use "<family>.writer", readers "<family>.reader". With ASCENTO_QOS_VARIANT=rt the
  "<family>.rt.reader" profile is taken where one exists: Deadline and Liveliness for real time and
  hardware (in lockstep, staleness is counted in sim steps instead, see ARCHITECTURE.md).

  control:   1 kHz control path. Reliable KEEP_LAST: a writer never blocks on a slow or paused
             reader (the oldest unacknowledged sample is dropped instead), synchronous publication
             (no extra thread hop). Data-sharing is OFF: with it, a reader process stopped (SIGSTOP,
             a debugger) while holding the notification mutex in its shared segment made writers
             time out with "Interprocess mutex timeout" and kept the reader from shutting down
             (framework_dds_functional_test, 2 runs in 5); the shared-memory transport alone
             showed neither and measured the same hop latency (test/bench/bench_hop_latency).
             The "ds" variant (ASCENTO_QOS_VARIANT=ds) turns data-sharing on for comparison.
  command:   operator and harness commands: reliable, a short history.
  state:     latest-value topics (mode, jump parameters, goal): reliable, transient local, so a
             late joiner gets the current value.
  event:     heartbeats, maneuver status, disturbances: reliable, a longer history.
  telemetry: downsampled copies "tm/<name>" for remote readers on WiFi: best effort, latest only.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ascento.udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Default: Fast DDS's builtin transports (shared memory on one host, UDPv4 between hosts),
         multicast discovery. -->
    <participant profile_name="ascento.participant">
      <rtps>
        <name>ascento</name>
      </rtps>
    </participant>
    <!-- UDPv4 only (no shared memory): nothing in /dev/shm, for comparison and for hosts where
         /dev/shm is not shared. -->
    <participant profile_name="ascento.participant.udp">
      <rtps>
        <name>ascento</name>
        <userTransports><transport_id>ascento.udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- control -->
    <data_writer profile_name="control.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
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
    </data_writer>
    <data_reader profile_name="control.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <data_writer profile_name="control.ds.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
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
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>
    <data_reader profile_name="control.rt.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <!-- 1 kHz topics: 10 missed periods is a dead input. -->
        <deadline><period><sec>0</sec><nanosec>10000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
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
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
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
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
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
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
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
