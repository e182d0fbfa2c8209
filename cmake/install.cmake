include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS ommpc EXPORT ommpcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ommpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ommpcTargets NAMESPACE ommpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ommpcConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ommpcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ommpcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ommpcConfig.cmake ${PROJECT_BINARY_DIR}/ommpcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ommpc)
