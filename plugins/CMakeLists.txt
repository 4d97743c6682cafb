# First-party plugins: plugins/<kind>/<name>/, each built with aura_add_plugin(), and the
# support library they link (plugins/support).
add_subdirectory(support)
foreach(kind monitors engines skills)
  file(GLOB _children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  list(SORT _children)
  foreach(dir IN LISTS _children)
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
