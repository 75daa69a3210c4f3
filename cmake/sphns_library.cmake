# Helpers that build and install the component libraries of sphns from their folders ("parts"):
# part P is include/sphns/P (headers) and src/P (sources, any depth).

# Where the package files (sphnsConfig.cmake, the export sets) are installed.
set(SPHNS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sphns)

# Fails configuration if a folder of include/sphns or src belongs to none of the given parts, so
# that a new folder cannot silently drop out of every library.
function(sphns_check_parts)
  file(GLOB _dirs LIST_DIRECTORIES true RELATIVE ${PROJECT_SOURCE_DIR}
       ${PROJECT_SOURCE_DIR}/include/sphns/* ${PROJECT_SOURCE_DIR}/src/*)
  foreach(dir IN LISTS _dirs)
    if(NOT IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${dir})
      continue()
    endif()
    get_filename_component(part ${dir} NAME)
    if(NOT part IN_LIST ARGN)
      message(FATAL_ERROR "${dir} belongs to no component: add '${part}' to SPHNS_SEARCH_PARTS "
                          "or SPHNS_SPH_PARTS in CMakeLists.txt")
    endif()
  endforeach()
endfunction()

# sphns_add_library(<target> <export name> <parts>...): a library of the parts' sources, alias
# sphns::<export name>, with the include directory, C++20 and the private warnings.
function(sphns_add_library target export_name)
  set(_globs "")
  foreach(part IN LISTS ARGN)
    list(APPEND _globs ${PROJECT_SOURCE_DIR}/src/${part}/*.cpp)
  endforeach()
  file(GLOB_RECURSE _sources CONFIGURE_DEPENDS ${_globs})
  add_library(${target} ${_sources})
  add_library(sphns::${export_name} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  # BUILD_INTERFACE: the warnings target is never exported to users.
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:sphns_warnings>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                             EXPORT_NAME ${export_name})
endfunction()

# sphns_install_component(<target> <component> <export set> <parts>...): installs the library,
# the parts' headers and the export set <export set>.cmake, all in install component
# <component>.
function(sphns_install_component target component export_set)
  install(TARGETS ${target} EXPORT ${export_set} COMPONENT ${component})
  foreach(part IN LISTS ARGN)
    if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/include/sphns/${part})
      install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/sphns/${part}
              DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphns COMPONENT ${component})
    endif()
  endforeach()
  install(EXPORT ${export_set} NAMESPACE sphns:: DESTINATION ${SPHNS_INSTALL_CMAKEDIR}
          COMPONENT ${component})
endfunction()
