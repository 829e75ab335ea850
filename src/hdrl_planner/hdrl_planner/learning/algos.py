"""Names of the four algorithms (kept free of torch so the CLI starts fast)."""

ALGOS = ("tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg")
