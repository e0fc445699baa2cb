# The launcher, the `ascento` command and the deployment tooling.
