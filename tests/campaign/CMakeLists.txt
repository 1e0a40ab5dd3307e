# Tests of the campaign layer: campaign files, and `dragdem sweep` end to end
# (a full sweep of examples/smoke.toml, kill -9 and resume, Ctrl-C and resume).
dragdem_test(test_campaign SOURCES test_campaign.cpp test_estimate.cpp LIBS dragdem_campaign)
add_dependencies(test_campaign dragdem_cli)
# The Slurm scripts, the choice of what to resubmit and the merge of the
# tasks' result files, without a Slurm (tools/slurm-test runs a real one).
dragdem_test(test_slurm SOURCES test_slurm.cpp LIBS dragdem_campaign)
add_dependencies(test_slurm dragdem_cli)
