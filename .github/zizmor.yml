# zizmor (https://docs.zizmor.sh): the workflow's security audit, run offline by
# tests/test_ci_workflow.py. Actions are pinned to their major version tags (the release
# process of actions/* and mikepenz/*), not to commit hashes: this repository cannot look the
# hashes up, and a hash copied without checking is worse than a tag.
rules:
  unpinned-uses:
    config:
      policies:
        "*": ref-pin
