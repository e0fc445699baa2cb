<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS profiles of the stack (Fast DDS 2.9 XML). Every topic of config/topics.yaml names a family;
  writers use "<family>.writer", readers "<family>.reader". With ASCENTO_QOS_VARIANT=rt the
  "<family>.rt.reader" profile is taken where one exists: Deadline and Liveliness for real time and
  hardware (in lockstep, staleness is counted in sim steps instead, see ARCHITECTURE.md).

  control:   1 kHz control path. Reliable KEEP_LAST: a writer never blocks on a slow or paused
             reader (the oldest unacknowledged sample is dropped instead), synchronous publication
             (no extra thread hop), data-sharing for the plain FINAL types on one host.
  command:   operator and harness commands: reliable, a short history.
  state:     latest-value topics (mode, jump parameters, goal): reliable, transient local, so a
             late joiner gets the current value.
  event:     heartbeats, maneuver status, disturbances: reliable, a longer history.
  telemetry: downsampled copies "tm/<name>" for remote readers on WiFi: best effort, latest only.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="ascento.participant">
      <rtps>
        <name>ascento</name>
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
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="control.reader">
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
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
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
      </qos>
    </data_writer>
    <data_reader profile_name="command.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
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
      </qos>
    </data_writer>
    <data_reader profile_name="state.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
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
      </qos>
    </data_writer>
    <data_reader profile_name="event.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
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
      </qos>
    </data_writer>
    <data_reader profile_name="telemetry.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
