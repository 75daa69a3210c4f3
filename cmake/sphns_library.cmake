# Helpers that build and install the layer libraries of sphns (cmake/layers.cmake): layer L is
# include/sphns/L (headers) and src/L (sources, any depth), built as the library sphns_L.

# Where the package files (sphnsConfig.cmake, the export sets) are installed.
set(SPHNS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sphns)

# Fails configuration if a folder of include/sphns or src is not a layer of cmake/layers.cmake,
# so that a new folder cannot silently drop out of every library.
function(sphns_check_layer_folders)
  file(GLOB _dirs LIST_DIRECTORIES true RELATIVE ${PROJECT_SOURCE_DIR}
       ${PROJECT_SOURCE_DIR}/include/sphns/* ${PROJECT_SOURCE_DIR}/src/*)
  foreach(dir IN LISTS _dirs)
    if(NOT IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${dir})
      continue()
    endif()
    get_filename_component(layer ${dir} NAME)
    if(NOT layer IN_LIST SPHNS_LAYERS)
      message(FATAL_ERROR "${dir} is no layer: add '${layer}' to SPHNS_LAYERS in cmake/layers.cmake")
    endif()
  endforeach()
endfunction()

# sphns_add_layer(<layer> [LINKS <layer>...] [EXCLUDE <regex>]): the static library
# sphns_<layer>, alias sphns::<layer>, of the sources under src/<layer> (any depth; those whose
# path matches EXCLUDE left out), with the include directory, C++20, the private warnings and the
# build's own options (sphns_build_options: -ffp-contract=off, OpenMP), neither exported. It
# links the LINKS layers PUBLIC; configuration fails when one of them is not a layer that
# cmake/layers.cmake lets <layer> use. Private headers: src/ is on the private include path, so
# a layer reaches its own and lower layers' private headers as "<layer>/name.hpp". A layer left
# without sources (core under SPHNS_SEARCH_ONLY) is a header-only INTERFACE library.
function(sphns_add_layer layer)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXCLUDE" "LINKS")
  foreach(dep IN LISTS arg_LINKS)
    if(NOT dep IN_LIST SPHNS_LAYER_USES_${layer})
      message(FATAL_ERROR "layer ${layer} links ${dep}, which it may not use (cmake/layers.cmake: "
                          "${layer} uses ${SPHNS_LAYER_USES_${layer}})")
    endif()
  endforeach()
  file(GLOB_RECURSE _sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${layer}/*.cpp)
  if(arg_EXCLUDE)
    list(FILTER _sources EXCLUDE REGEX "${arg_EXCLUDE}")
  endif()
  set(target sphns_${layer})
  if(_sources)
    add_library(${target} ${_sources})
    set(public PUBLIC)
  else()
    add_library(${target} INTERFACE)
    set(public INTERFACE)
  endif()
  add_library(sphns::${layer} ALIAS ${target})
  target_include_directories(${target} ${public}
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} ${public} cxx_std_20)
  foreach(dep IN LISTS arg_LINKS)
    target_link_libraries(${target} ${public} sphns_${dep})
  endforeach()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${layer})
  if(NOT _sources)
    return()
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # BUILD_INTERFACE: the warnings and the build's options are never exported to users.
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:sphns_warnings>
                                          $<BUILD_INTERFACE:sphns_build_options>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# sphns_install_component(<component> <export set> <layer>... [EXCLUDE_HEADERS <name>...]):
# installs the layers' libraries, their headers (less the EXCLUDE_HEADERS file names) and the
# export set <export set>.cmake, all in install component <component>.
function(sphns_install_component component export_set)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "EXCLUDE_HEADERS")
  set(_excluded "")
  foreach(name IN LISTS arg_EXCLUDE_HEADERS)
    list(APPEND _excluded PATTERN ${name} EXCLUDE)
  endforeach()
  foreach(part IN LISTS arg_UNPARSED_ARGUMENTS)
    install(TARGETS sphns_${part} EXPORT ${export_set} COMPONENT ${component})
    if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/include/sphns/${part})
      install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/sphns/${part}
              DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphns COMPONENT ${component} ${_excluded})
    endif()
  endforeach()
  install(EXPORT ${export_set} NAMESPACE sphns:: DESTINATION ${SPHNS_INSTALL_CMAKEDIR}
          COMPONENT ${component})
endfunction()
