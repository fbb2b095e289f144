# Lets other repositories run locomo's animation-set lint as a pre-commit hook.
# Every staged YAML file is handed to `locomo lint --only-animsets`, which checks those that are
# animation sets wherever they live (the animset schema modeline, or the set's top-level keys such as
# format: and stances:; see toolkit/validate/discover.py) and names the YAML files it skipped.
- id: locomo-lint
  name: locomo lint (animation sets)
  description: Validate locomo animation sets anywhere in the repository; warnings fail.
  entry: locomo lint --only-animsets
  language: python
  types: [yaml]
