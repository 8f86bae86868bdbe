# One library per pipeline stage; the CLI links them together.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(simulate)
add_subdirectory(cli)
