class FormationEnv:
    pass
