foreach(sub io documents analysis charts execution)
  add_subdirectory(${sub})
endforeach()
