# Campaigns and federations beyond one machine (issue 20): real daemons (a one-node Slurm
# cluster, sshd in network namespaces) started and stopped by each test's own fixture.
# Every test here carries the ctest label `cluster`; a test whose daemons cannot run on
# this machine is skipped with the reason (exit code 77, SKIP_RETURN_CODE), not passed.
set(AAR_CLUSTER_SKIP 77)
