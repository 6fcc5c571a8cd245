# expect: not_yaml.yaml:5:1: error: not valid YAML
duration: 1.0
robots:
  - name: [unclosed
