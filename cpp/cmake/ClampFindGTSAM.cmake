# Provides the imported target clamp::gtsam: GTSAM with the Eigen, Boost and TBB it needs.
#
# Debian's GTSAM package ships a CMake config whose exports name a libCppUnitLite.a that the
# package does not contain, so find_package(GTSAM) stops with an error there. We therefore look
# for the library and headers directly (GTSAM_ROOT may point at an installation), and fall back to
# GTSAM's own config only when the direct search finds nothing.
if(TARGET clamp::gtsam)
  return()
endif()

include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(Boost)

find_path(CLAMP_GTSAM_INCLUDE_DIR gtsam/config.h HINTS ${GTSAM_ROOT} ENV GTSAM_ROOT PATH_SUFFIXES include)
find_library(CLAMP_GTSAM_LIBRARY gtsam HINTS ${GTSAM_ROOT} ENV GTSAM_ROOT PATH_SUFFIXES lib)
find_library(CLAMP_TBB_LIBRARY tbb)

if(CLAMP_GTSAM_INCLUDE_DIR AND CLAMP_GTSAM_LIBRARY)
  add_library(clamp::gtsam INTERFACE IMPORTED)
  set(_clamp_gtsam_libs ${CLAMP_GTSAM_LIBRARY})
  if(CLAMP_TBB_LIBRARY)
    list(APPEND _clamp_gtsam_libs ${CLAMP_TBB_LIBRARY})
  endif()
  set_target_properties(clamp::gtsam PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CLAMP_GTSAM_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_clamp_gtsam_libs};Eigen3::Eigen;Boost::boost")
  unset(_clamp_gtsam_libs)
else()
  find_package(GTSAM CONFIG)
  if(NOT TARGET gtsam)
    message(FATAL_ERROR
      "clamp_factors needs GTSAM 4.2 (libgtsam and its headers), which was not found. "
      "Install it with scripts/install-deps.sh from the clamp repository, or set GTSAM_ROOT.")
  endif()
  add_library(clamp::gtsam INTERFACE IMPORTED)
  set_target_properties(clamp::gtsam PROPERTIES INTERFACE_LINK_LIBRARIES "gtsam;Eigen3::Eigen;Boost::boost")
endif()
