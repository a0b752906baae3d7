# The ci profile under the second law (Hertz-Mindlin with e, docs/contact-law.md): its own bed,
# compressed under that law. For `make validate PROFILE=ci-mindlin` (not in the CI tests).
profile: ci-mindlin
inherits: ci

drag:
  law: mindlin
