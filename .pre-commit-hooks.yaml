# Lets other repositories run locomo's animation-set lint as a pre-commit hook.
- id: locomo-lint
  name: locomo lint (animation sets)
  description: Validate locomo animation sets; warnings fail.
  entry: locomo lint
  language: python
  files: (^|/)animsets/.*\.ya?ml$
  types: [yaml]
