add_subdirectory(ptmkit)
