# tests for radcal_spline
