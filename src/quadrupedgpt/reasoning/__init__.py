"""Reasoning: the Reasoner protocol, an OpenAI-compatible LMM client, the offline reasoner, prompts."""
