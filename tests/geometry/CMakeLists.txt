# tests for radcal_geometry
