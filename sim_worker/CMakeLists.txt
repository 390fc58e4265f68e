# The simulation worker: physics, control, skills, interpreter, observation, episode loop.
foreach(part physics control skills script observe oracle episode worker tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main/CMakeLists.txt)
  add_subdirectory(main)
endif()
