"""pytest configuration shared by the suite."""


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running checks (valgrind, importers built from source); "
                                       "deselect with -m 'not slow'")
