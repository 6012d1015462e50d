# (being written: core library, runner)
