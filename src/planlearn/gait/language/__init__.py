"""The action-domain language (paper §4, Tables 2–3): linear expressions and literals (``expr``), the parsed domain
(``domain``), its grammar (``syntax``) and the parser (``parser``); the shipped domains are in ``domains/``."""
