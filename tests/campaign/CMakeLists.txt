# Tests of the campaign layer: campaign files, and `dragdem sweep` end to end
# (a full sweep of examples/smoke.toml, kill -9 and resume, Ctrl-C and resume).
dragdem_test(test_campaign SOURCES test_campaign.cpp test_estimate.cpp LIBS dragdem_campaign)
add_dependencies(test_campaign dragdem_cli)
