add_subdirectory(radcal)
