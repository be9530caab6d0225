# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of build/bin/roomscan: exit codes and messages.
set(RS $<TARGET_FILE:roomscan>)
set(SAMPLE ${PROJECT_SOURCE_DIR}/data/sample/tiny_room.pcd)

add_test(NAME cli_help COMMAND ${RS} --help)
add_test(NAME cli_version COMMAND ${RS} --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "roomscan ${PROJECT_VERSION}")
add_test(NAME cli_info_sample COMMAND ${RS} info ${SAMPLE})
set_tests_properties(cli_info_sample PROPERTIES PASS_REGULAR_EXPRESSION "points +[0-9]+ \\([0-9]+ x [0-9]+, organized\\)")

# roomscan_expect_failure(<name> <exit code> <stderr regex> args...)
function(roomscan_expect_failure name code regex)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXPECT_CODE=${code} -DEXPECT_REGEX=${regex}
    "-DCOMMAND=${RS};${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
endfunction()
roomscan_expect_failure(cli_no_subcommand 2 "subcommand")
roomscan_expect_failure(cli_unknown_option 2 "--bogus" info --bogus ${SAMPLE})
roomscan_expect_failure(cli_missing_file 1 "no such file" info /nonexistent.pcd)
roomscan_expect_failure(cli_not_a_pcd 1 "not a valid PCD" info ${PROJECT_SOURCE_DIR}/README.md)
