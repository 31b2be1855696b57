# expect: <top>: the file is empty
# (nothing else: a config needs robot: and task:)
