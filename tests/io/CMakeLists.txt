# tests for radcal_io
