# A YAML file with a syntax error on line 5 (a key indented under a plain value), for config_reader_test.
name: bad
width: 640
height: 480
  fx: 517.3
