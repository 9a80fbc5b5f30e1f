add_subdirectory(lvst)
