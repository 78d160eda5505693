# brickfit's version has one home, pyproject.toml. Built by scikit-build-core it arrives as
# SKBUILD_PROJECT_VERSION; a plain CMake build reads it from the file. Sets BRICKFIT_VERSION.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(BRICKFIT_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  set(_bf_pyproject "${CMAKE_CURRENT_LIST_DIR}/../../pyproject.toml")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_bf_pyproject}")
  file(STRINGS "${_bf_pyproject}" _bf_version_line REGEX "^version = \"[^\"]+\"")
  string(REGEX REPLACE "^version = \"([^\"]+)\".*" "\\1" BRICKFIT_VERSION "${_bf_version_line}")
endif()
if(NOT BRICKFIT_VERSION MATCHES "^[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "brickfit: no version found in pyproject.toml (got '${BRICKFIT_VERSION}')")
endif()
