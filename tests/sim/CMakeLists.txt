# tests for radcal_sim
