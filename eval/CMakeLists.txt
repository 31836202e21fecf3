# eval/: what turns the libraries into runs and figures — metrics, config, run pipelines, reports, and the CLI.
add_subdirectory(metrics)
add_subdirectory(config)
add_subdirectory(run)
add_subdirectory(report)
add_subdirectory(cli)
