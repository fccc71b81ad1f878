# tests for radcal_online: one executable per part of the module, each on plain inputs built in
# the test (no solver runs), so that they take milliseconds.
