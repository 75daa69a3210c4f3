# conformance tests: being written
