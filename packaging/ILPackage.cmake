# The Debian package (docs/install.md): `cmake --build build --target package` writes
# build/il_<version>_<arch>.deb with everything `cmake --install` installs (runner, plugins,
# libraries, headers, the CMake package, the Python package), the example configs and the docs.
# One package, not a runtime/-dev split: the SDK is small and a plugin author needs the runner too.

# Examples and docs are part of the install too (so `cmake --install` and the .deb agree).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/il/configs)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_LIST_DIR}/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

set(IL_PACKAGE_MAINTAINER "il maintainers <il-maintainers@example.org>" CACHE STRING
    "The Maintainer field of the .deb (\"Name <email>\")")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME il)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT ${IL_PACKAGE_MAINTAINER})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "imitation-learning experiment framework (runner, plugins, SDK)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # il_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The long description; CPack puts the summary above it and indents each line (deb-control(5)).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "The runner executes YAML experiment specs whose environments, policies and
algorithms are shared-library plugins: CarRacing and point-mass envs, MLP/CNN
policies (libtorch), PPO, CEM, behaviour cloning and DAgger, evaluation and
reports. Includes the plugin SDK (headers, CMake package ILFramework with
il::sdk, il::host, il::nn, il::imitation and il::report), the Python package il and
example specs in /usr/share/il/configs.")
# Depends from the ELF files' needs (dpkg-shlibdeps, from dpkg-dev): libtorch, Box2D, OpenCV, HDF5...
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The package's own libraries, so dpkg-shlibdeps resolves them inside the package.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_INSTALL_LIBDIR})
# The report's plots (gnuplot) and the Python package (numpy) are optional parts;
# building an out-of-tree plugin needs a compiler, CMake and the dependencies' headers.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox | gnuplot, python3 (>= 3.11), python3-numpy")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, g++, nlohmann-json3-dev, libspdlog-dev, libtorch-dev")
include(CPack)
