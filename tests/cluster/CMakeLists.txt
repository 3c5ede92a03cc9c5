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
