include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Two export sets: ommpc::core alone (Eigen only), and the layers that need yaml-cpp (ommpc::io,
# ommpc::sim, ommpc::ommpc), so that a consumer of ommpc::core never looks for yaml-cpp.
install(TARGETS ommpc_core EXPORT ommpcCoreTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ommpcCoreTargets NAMESPACE ommpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
if(TARGET ommpc_io)
  install(TARGETS ommpc_io ommpc_sim ommpc EXPORT ommpcTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ommpcTargets NAMESPACE ommpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ommpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ommpcConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ommpcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ommpcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ommpcConfig.cmake ${PROJECT_BINARY_DIR}/ommpcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
