add_subdirectory(bus)
add_subdirectory(vision)
add_subdirectory(cli)
