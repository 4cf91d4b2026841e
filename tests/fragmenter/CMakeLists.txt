# fragmenter tests: filled by the fragmenter issue
