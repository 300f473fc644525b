# One Debian package of the whole of torsim (issue 36):
#   cmake --build build --target package   ->  build/torsim_<version>_<arch>.deb
# It installs under /usr: the CLI, the libraries (SDK, core, files, commands),
# the plugins, the headers and CMake package (out-of-tree plugins), the
# configs, studies, Slurm scripts and plugin template (share/torsim), the docs,
# and the Python module in /usr/lib/python3/dist-packages, where Debian's
# python3 finds it. Its Depends come from dpkg-shlibdeps, plus the Python
# packages the module imports. tests/package/run.sh unpacks it and uses it.

# The Slurm scripts and the plugin template, beside the configs and studies.
install(PROGRAMS studies/slurm-submit.sh studies/slurm-task.sh studies/slurm-merge.sh
        DESTINATION ${CMAKE_INSTALL_DATADIR}/torsim/studies)
install(DIRECTORY plugins/template/ DESTINATION ${CMAKE_INSTALL_DATADIR}/torsim/plugin-template)
# Debian's copyright and changelog (lintian).
install(FILES cmake/package/copyright DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/torsim)
set(_changelog ${PROJECT_BINARY_DIR}/changelog.gz)  # a native package's name
add_custom_command(OUTPUT ${_changelog}
  COMMAND gzip -n -9 -c ${PROJECT_SOURCE_DIR}/cmake/package/changelog > ${_changelog}
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/package/changelog VERBATIM)
add_custom_target(torsim_changelog ALL DEPENDS ${_changelog})
install(FILES ${_changelog} DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/torsim)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME torsim)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "torsim developers <torsim@users.noreply.github.com>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "simulator of soft-fingered hands with torsional fingertips")
set(CPACK_PACKAGE_DESCRIPTION "torsim simulates two 3-DOF fingers with torsional fingertip joints rolling on
 an object, with swappable contact models, controllers and integrators as
 plugins, parameter studies into HDF5 on one machine or a Slurm cluster, and a
 Python module.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, python3-h5py, python3-xarray, python3-h5netcdf")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, python3-pandas, chromium")
set(CPACK_STRIP_FILES ON)
# The shared libraries' shlibs file, and ldconfig run by a trigger (not the
# maintainer scripts): lintian's policy for a package shipping them.
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
file(WRITE ${PROJECT_BINARY_DIR}/package/triggers "activate-noawait ldconfig\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_BINARY_DIR}/package/triggers)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
