# Campaigns and federations beyond one machine (issue 20): real daemons (a one-node Slurm
# cluster, sshd in network namespaces) started and stopped by each test's own fixture.
# Every test here carries the ctest label `cluster`; a test whose daemons cannot run on
# this machine is skipped with the reason (exit code 77, SKIP_RETURN_CODE), not passed.
set(AAR_CLUSTER_SKIP 77)

# A campaign through a one-node Slurm cluster (munged, slurmctld, slurmd started by the
# test in a temporary folder): --slurm with batching, a cancelled array task, --resume,
# and the cells and every run's result files equal to the local campaign's.
if(TARGET aar_federation AND TARGET aar_scenario)
  add_test(NAME Cluster.SlurmCampaign
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_campaign.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Cluster.SlurmCampaign PROPERTIES TIMEOUT 600 LABELS cluster
    SKIP_RETURN_CODE ${AAR_CLUSTER_SKIP})
endif()
# --slurm --dds: two DDS federations as array tasks at the same time, each on its own
# domain (AAR_DOMAIN_RANGE 231-232, reserved here, with its own lock folder), bit for bit
# the in-process runs.
if(TARGET aar_federation AND TARGET aar_scenario AND TARGET aar_time_master AND TARGET aar_domain_probe
   AND TARGET aar_atmosphere AND TARGET aar_tanker AND TARGET aar_receiver_exe AND TARGET aar_sensor AND TARGET aar_guidance)
  add_test(NAME Cluster.SlurmCampaignDds
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_dds.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Cluster.SlurmCampaignDds PROPERTIES TIMEOUT 900 LABELS cluster
    SKIP_RETURN_CODE ${AAR_CLUSTER_SKIP})
endif()
# Federations over ssh (deploy/launcher/ssh_hosts.py): an sshd in each of three routed
# network namespaces (hosts.Netns), started and stopped by test_ssh.py; DDS domain 229.
if(TARGET aar_scenario AND TARGET aar_time_master AND TARGET aar_atmosphere AND TARGET aar_tanker
   AND TARGET aar_receiver_exe AND TARGET aar_sensor AND TARGET aar_guidance)
  add_test(NAME Cluster.SshFederation
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_ssh.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Cluster.SshFederation PROPERTIES TIMEOUT 900 LABELS cluster
    SKIP_RETURN_CODE ${AAR_CLUSTER_SKIP})
endif()
# How runs are split over array tasks (no cluster needed).
add_test(NAME Cluster.SlurmBatching COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_batching.py)
set_tests_properties(Cluster.SlurmBatching PROPERTIES LABELS cluster)
