find_package(CLI11 CONFIG REQUIRED)
file(GLOB OMMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ommpc_cli ${OMMPC_APP_SOURCES})
set_target_properties(ommpc_cli PROPERTIES OUTPUT_NAME ommpc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(ommpc_cli PRIVATE ommpc::ommpc CLI11::CLI11 ommpc_build_flags
                                        $<TARGET_NAME_IF_EXISTS:ommpc_benchcases>)
install(TARGETS ommpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
