<?xml version="1.0" encoding="UTF-8"?>
<!-- Discovery-server client (issue 7): the profiles of udp.xml (UDP only, no shared
     memory, no data-sharing) with CLIENT discovery: participants announce themselves only
     to a Fast DDS discovery server (fast-discovery-server -i 0 -l IP -p PORT), never by
     multicast, so runs work on networks without multicast. The server's GUID prefix is
     fixed by its id (44.53.<id>.5f.45.50.52.4f.53.49.4d.41, the prefix
     fast-discovery-server -i <id> uses). This file points at 127.0.0.1:11811 (id 0);
     the launcher (deploy/launcher/hosts.py) writes a copy per run with the address, port
     and id of deployment.discovery_server and points AAR_QOS_DIR at it.
     Keep the profiles below equal to udp.xml's except for <discovery_config>. -->
<!-- aarsim QoS profiles (README.md, "Protocol"). Every participant of a run loads the
     same file; names are fixed: aar_participant, aar_data_*, aar_control_*, aar_join_*, aar_done_*.
     Liveliness: the participants' Join writers assert MANUAL_BY_TOPIC liveliness with a 1 s
     lease from a timer (aar_join_writer), so the master names a dead participant within
     about 1-2 s; StepDone carries none (protocol revision 2). The participant lease is
     infinite: Fast DDS 2.9.1 aborts (assertion in PDP.cpp) when a lease check races the
     removal of a participant that is leaving (deploy/launcher/TEARDOWN.md); without lease
     checks the race cannot happen. Announcements stay at every 0.4 s. All topics RELIABLE + TRANSIENT_LOCAL + KEEP_LAST:
     samples written before a late reader matched are still delivered. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>aar_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aar_participant">
      <rtps>
        <userTransports><transport_id>aar_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration>DURATION_INFINITY</leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>400000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Vehicle and state topics: history deep enough for a window of steps per
         instance, instances for many vehicles. -->
    <data_writer profile_name="aar_data_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples><max_instances>128</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance><allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No heartbeat piggybacked on the data (every writer): Fast DDS 2.9 adds a heartbeat to
             every sample while its history is full or a sample not yet acknowledged by every
             reader has left it (KEEP_LAST replaced it): readers acknowledge at heartbeats only,
             so with the 0.5 s heartbeat below that is nearly always; every reader then
             answers with an ACKNACK, sent from its event thread after heartbeatResponseDelay:
             two more thread wake-ups and one more message per pair and a few steps. Readers now
             answer the periodic heartbeats only; a lost sample is asked for at the next one
             (idl/PROTOCOL.md "QoS"). Measured: -15 % voluntary context switches, -16 % CPU per step
             (deploy/launcher/BENCH.md section 8). -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>1</sec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- nackSupressionDuration 50 ms (every writer), not Fast DDS's 0: after every sample
           sent to a reliable reader Fast DDS 2.9 (re)starts that reader's NACK-suppression
           timer, and a timer started from idle wakes the participant's event thread; at 0 it
           expires at once, so every delivery cost one more thread wake-up in the writing
           process. At 50 ms one wake-up serves every sample of that window (a lost sample's
           NACK is honoured once the window is over; the heartbeats below ask for it anyway).
           Measured: -30 % context switches, -19 % CPU per step (deploy/launcher/BENCH.md). -->
      <!-- 0.5 s, not 50 ms: a writer heartbeats every matched reader while any sample is
           unacknowledged, i.e. always in a run, and every reader answers (idl/PROTOCOL.md "QoS"). -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>500000000</nanosec></heartbeatPeriod><nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="aar_data_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples><max_instances>128</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance><allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Join and Tick: the latest sample per instance is what matters. -->
    <data_writer profile_name="aar_control_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod><nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration></times>
    </data_writer>
    <data_reader profile_name="aar_control_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Join writers of the participants (protocol revision 2, idl/PROTOCOL.md): MANUAL_BY_TOPIC
         liveliness, 1 s lease, asserted by a timer every 0.2 s (never per sample: a Join is
         written once). The master's second Join reader, aar_join_alive_reader, requests it and
         names a participant whose Join writer's lease expires (a kill -9 within about 1.2 s).
         Not on StepDone any more: Fast DDS 2.9 restarts a liveliness timer on the writing and
         the reading side for every sample of a writer with a finite lease (any kind), which
         cost about 40 % of strict lockstep's wall time (deploy/launcher/BENCH.md section 12);
         AUTOMATIC or MANUAL_BY_PARTICIPANT cannot name the dead one in 2.9 (same section). -->
    <data_writer profile_name="aar_join_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod><nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration></times>
    </data_writer>
    <data_reader profile_name="aar_join_alive_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- StepDone: keyed by roster index; no liveliness QoS (revision 2: see the Join profiles). -->
    <data_writer profile_name="aar_done_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod><nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration></times>
    </data_writer>
    <data_reader profile_name="aar_done_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>512</max_samples><max_instances>512</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
