"""Sub-commands of ``boretrace`` that live in their own modules; ``cli`` registers them."""
