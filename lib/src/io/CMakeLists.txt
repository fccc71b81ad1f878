# radcal_io: strict readers and writers for the file formats radcal exchanges.
add_library(radcal_io INTERFACE)
target_link_libraries(radcal_io INTERFACE radcal_core)
