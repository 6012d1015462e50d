# The Debian package (packaging/ILPackage.cmake), built by cpack from this build into a scratch
# folder (the build tree itself is not touched), extracted with `dpkg -x` and run from there.
find_program(IL_DPKG_DEB dpkg-deb)
if(NOT IL_DPKG_DEB)
  message(STATUS "tests/package: skipped (dpkg-deb not found)")
  return()
endif()
set(_torch_plugins "$<IF:$<TARGET_EXISTS:il_nn>,mlp;cnn;cnn_actor_critic;mlp_actor_critic;ppo;bc;dagger;shift,>")
# Default suite (~10 s): the package's files, metadata and a run from the extracted root. Depends
# is not computed here (dpkg-shlibdeps takes ~30 s): package_deb_depends checks it.
add_test(NAME package_deb_runs_from_extracted_root
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/runs
          -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DVERSION=${PROJECT_VERSION} "-DTORCH_PLUGINS=${_torch_plugins}"
          -DSHLIBDEPS=OFF "-DPYTHON=$<$<TARGET_EXISTS:il_python>:${Python3_EXECUTABLE}>" -P ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.cmake)
set_tests_properties(package_deb_runs_from_extracted_root PROPERTIES TIMEOUT 300)
# The real package (dpkg-shlibdeps): Depends names the runtime packages of libtorch, Box2D, OpenCV
# and HDF5. ~35 s on the shared 2-core machine, so `long`.
add_test(NAME package_deb_depends
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/depends
          -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DVERSION=${PROJECT_VERSION} "-DTORCH_PLUGINS=${_torch_plugins}"
          -DSHLIBDEPS=ON -DEXPECT_TORCH=$<TARGET_EXISTS:il_nn> -P ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.cmake)
set_tests_properties(package_deb_depends PROPERTIES TIMEOUT 600 LABELS long)

# A torch plugin built out of tree against the installed il::imitation / il::nn and run by the
# installed runner. Compiling one torch translation unit takes ~70 s here, so `long`.
if(TARGET il_imitation)
  add_test(NAME out_of_tree_torch_plugin
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree_torch -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_torch.cmake)
  set_tests_properties(out_of_tree_torch_plugin PROPERTIES TIMEOUT 900 LABELS long)
endif()
